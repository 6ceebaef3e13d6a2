"""Ablation: now the sweep spec benchmarks/sweeps/ablation.toml, run through `lpv sweep`
(Ray: a local runtime by default). This script is a thin wrapper that runs it and prints
the summary table:

    .venv/bin/python benchmarks/run_ablation.py [--out DIR] [any `lpv sweep` option]

Results: DIR (default out/ablation)/summary.md, .csv and .png, one folder per job under
DIR/jobs; references are cached in DIR/cache. A variant of the defaults for every row (the
old --set FIELD=VALUE) goes into the spec's [settings] table of a copy of it;
benchmarks/sweeps/variants.toml is the variants table's sweep.
"""

from __future__ import annotations

import sys
from pathlib import Path

from lpv import cli

SPEC = Path(__file__).parent / "sweeps" / "ablation.toml"


def main(argv: list[str]) -> int:
    out = argv[argv.index("--out") + 1] if "--out" in argv else "out/ablation"
    rest = [a for i, a in enumerate(argv) if a != "--out" and (i == 0 or argv[i - 1] != "--out")]
    status = cli.main(["sweep", str(SPEC), "--out", out, *rest])
    summary = Path(out) / "summary.md"
    if summary.is_file():
        print(summary.read_text(), end="")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
