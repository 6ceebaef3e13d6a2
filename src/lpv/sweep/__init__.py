"""`lpv sweep`: scenes x cameras x frames x settings from a TOML spec, rendered on Ray
(a local runtime by default, or a cluster), resumable, with a summary table and figure.

    from lpv.sweep import load_spec, run_sweep
    run_sweep("benchmarks/sweeps/ablation.toml", "out/ablation")
"""

from .runner import run_sweep
from .spec import Job, load_spec

__all__ = ["Job", "load_spec", "run_sweep"]
