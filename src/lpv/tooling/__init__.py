"""Tooling around the renderer: benchmarks (bench), flicker measurement (stability),
video and picture-sequence output (video), and the terminal progress line (progress)."""
