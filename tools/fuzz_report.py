"""Run N mutated scene files per kind through the loader and count what escapes as anything
other than InputError (and what takes over a second): `python tools/fuzz_report.py 250`."""

from __future__ import annotations

import collections
import sys
import tempfile
import time
import traceback
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from fuzz_inputs import KINDS, mutate

from lpv.errors import InputError
from lpv.scene import load_scene


def run_case(kind: str, seed: int, folder: Path):
    name, files = mutate(kind, seed)
    case = folder / f"{kind}-{seed}"
    case.mkdir()
    for file, data in files.items():
        (case / file).write_bytes(data)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            load_scene(case / name)
        outcome = "ok"
    except InputError as exc:
        outcome = "InputError"
        assert "\n" not in str(exc)
    except BaseException as exc:  # noqa: BLE001 - counting escapes is the point
        outcome = f"{type(exc).__name__}: {traceback.format_exc().strip().splitlines()[-3].strip()}"
        caught = []
    return outcome, time.perf_counter() - t0, [str(w.category.__name__) for w in caught]


def main(per_kind: int) -> int:
    counts, escapes, slow, warned = (
        collections.Counter(),
        collections.Counter(),
        [],
        collections.Counter(),
    )
    with tempfile.TemporaryDirectory() as tmp:
        for kind in KINDS:
            for seed in range(per_kind):
                outcome, seconds, ws = run_case(kind, seed, Path(tmp))
                counts[outcome if outcome in ("ok", "InputError") else "escape"] += 1
                if outcome not in ("ok", "InputError"):
                    escapes[outcome] += 1
                if seconds > 1.0:
                    slow.append((kind, seed, round(seconds, 1)))
                warned.update(ws)
    print(dict(counts), "slow:", slow, "warnings:", dict(warned))
    for outcome, n in escapes.most_common():
        print(f"{n:5d}  {outcome}")
    return 1 if escapes else 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 250))
