"""Wall time of a 16-job sweep (benchmarks/sweeps/scaling.toml: 2 scenes x 8 settings, or
--spec sweeps/scaling-frames.toml: 16 frames of an animation) on a local Ray runtime of
2 CPUs: 1 worker (1 llvmpipe thread), 2 workers (1 thread each) and 1 worker claiming both
CPUs (2 llvmpipe threads), each from an empty output folder, the three interleaved.

    .venv/bin/python benchmarks/run_sweep_scaling.py [--spec FILE] [--repeats 3] [--out FILE]

wall_s is the whole run_sweep as `lpv sweep` calls it (keying the jobs, Ray's start, the
summary); jobs_s from the runtime being up to the last job's end (the actors' start, GL
contexts and shader compilation included).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import tempfile
from pathlib import Path

from common import write_report

from lpv.sweep import run_sweep

SPEC = Path(__file__).parent / "sweeps" / "scaling.toml"
CONFIGS = {
    "1 worker": {"workers": 1},
    "2 workers": {"workers": 2},
    "1 worker, 2 CPUs": {"workers": 1, "cpus_per_worker": 2},
}


def run(spec: Path, options: dict) -> dict:
    out = Path(tempfile.mkdtemp(prefix="lpv-scaling-"))
    try:
        result = run_sweep(spec, out, num_cpus=2, progress=False, **options)
        if result["ran"] != 16 or result["failed"]:
            raise SystemExit(f"expected 16 finished jobs, got {result}")
        renders = [json.loads(f.read_text())["render_s"] for f in out.glob("jobs/*/result.json")]
        return {
            "wall_s": result["wall_s"],
            "jobs_s": result["jobs_s"],
            "job_render_s": statistics.median(renders),
            "load": os.getloadavg()[0],
        }
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--spec", type=Path, default=SPEC)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    runs = {name: [] for name in CONFIGS}
    for _ in range(args.repeats):
        for name, options in CONFIGS.items():
            runs[name].append(run(args.spec, options))
            r = runs[name][-1]
            print(
                f"{name:18s} wall {r['wall_s']:5.1f} s, jobs {r['jobs_s']:5.1f} s, median "
                f"job {r['job_render_s']:.2f} s (load average {r['load']:.1f})"
            )
    medians = {
        name: {k: statistics.median(r[k] for r in rs) for k in ("wall_s", "jobs_s", "job_render_s")}
        for name, rs in runs.items()
    }
    for name, m in medians.items():
        print(f"{name:18s} median wall {m['wall_s']:5.1f} s, jobs {m['jobs_s']:5.1f} s")
    write_report(
        args.out,
        {
            "jobs": 16,
            "spec": args.spec.name,
            "cpus": os.cpu_count(),
            "runs": runs,
            "median": medians,
        },
    )


if __name__ == "__main__":
    main()
