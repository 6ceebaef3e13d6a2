"""Wall time of a 16-job sweep (benchmarks/sweeps/scaling.toml) on a local Ray runtime of
2 CPUs: 1 worker (1 llvmpipe thread), 2 workers (1 thread each) and 1 worker claiming both
CPUs (2 llvmpipe threads), each from an empty output folder, the three interleaved.

    .venv/bin/python benchmarks/run_sweep_scaling.py [--repeats 2] [--out FILE]

Each time is `lpv sweep` as a user runs it, in its own process: Ray's start, keying the
jobs (loading the scenes), the actors' GL contexts and shader compilation included.
"""
from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import write_report

SPEC = Path(__file__).parent / "sweeps" / "scaling.toml"
CONFIGS = {"1 worker": ["--workers", "1"], "2 workers": ["--workers", "2"],
           "1 worker, 2 CPUs": ["--workers", "1", "--cpus-per-worker", "2"]}


def run(args: list[str]) -> float:
    out = Path(tempfile.mkdtemp(prefix="lpv-scaling-"))
    try:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "lpv", "sweep", str(SPEC), "--out", str(out),
                        "--num-cpus", "2", *args], check=True, capture_output=True)
        seconds = time.perf_counter() - t0
        assert len(list((out / "jobs").glob("*/result.json"))) == 16
        return seconds
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    times = {name: [] for name in CONFIGS}
    for _ in range(args.repeats):
        for name, flags in CONFIGS.items():
            times[name].append(run(flags))
            print(f"{name}: {times[name][-1]:.1f} s (load {os.getloadavg()[0]:.1f})")
    report = {"jobs": 16, "spec": str(SPEC.name), "cpus": os.cpu_count(),
              "wall_s": times, "median_s": {k: statistics.median(v) for k, v in times.items()},
              "load_average_after": os.getloadavg()}
    for name, median in report["median_s"].items():
        print(f"{name:18s} median {median:.1f} s")
    write_report(args.out, report)


if __name__ == "__main__":
    main()
