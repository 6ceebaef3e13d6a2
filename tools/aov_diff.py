"""Before/after check for changes that must not change the pictures.

    python tools/aov_diff.py save DIR              # this checkout's AOVs
    python tools/aov_diff.py save DIR --rev HEAD~1 # another commit's (a temporary worktree)
    python tools/aov_diff.py diff BEFORE AFTER     # exit 1 if any AOV differs

`save` renders every built-in scene at 128x128 with each volume method (the default
gathered volume and the propagation, `--gi lpv`) and writes all AOVs to DIR/SCENE-GI.npz.
`diff` compares each AOV as max |after - before| / max |before| (relative to the AOV's
peak, so that dark pixels do not dominate) against --tolerance (default 1e-5).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

METHODS = ("gathered", "lpv")
SIZE = 128


def save(out: Path) -> None:
    import lpv
    from lpv.renderer import AOVS, EXTRA_AOVS
    from lpv.scene import BUILTIN

    out.mkdir(parents=True, exist_ok=True)
    with lpv.Renderer(lpv.Settings(width=SIZE, height=SIZE)) as renderer:
        for name in sorted(BUILTIN):
            scene = lpv.load_scene(name)
            for gi in METHODS:
                renderer.settings = lpv.Settings(width=SIZE, height=SIZE, gi=gi)
                frame = renderer.render(scene, aovs=AOVS + EXTRA_AOVS)
                np.savez_compressed(out / f"{name}-{gi}.npz", **frame.aovs)
                print(f"saved {name} {gi}")


def save_rev(out: Path, rev: str) -> None:
    """Runs `save` in a temporary worktree of `rev`, with that commit's package."""
    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(root), "worktree", "add", "-q", "--detach",
                        str(tree), rev], check=True)  # fmt: skip
        try:
            env = dict(os.environ, PYTHONPATH=str(tree / "src"))
            script = Path(__file__).resolve()
            subprocess.run([sys.executable, str(script), "save", str(out.resolve())],
                           cwd=tree, env=env, check=True)  # fmt: skip
        finally:
            subprocess.run(["git", "-C", str(root), "worktree", "remove", "--force", str(tree)],
                           check=False)  # fmt: skip


def diff(before: Path, after: Path, tolerance: float) -> int:
    worst, failed = 0.0, []
    files = sorted(before.glob("*.npz"))
    if not files:
        print(f"no .npz files in {before}", file=sys.stderr)
        return 2
    for path in files:
        other = after / path.name
        if not other.exists():
            failed.append(f"{path.name}: missing in {after}")
            continue
        a, b = np.load(path), np.load(other)
        for aov in a.files:
            peak = float(np.abs(a[aov]).max())
            err = float(np.abs(b[aov] - a[aov]).max()) / peak if peak > 0 else 0.0
            worst = max(worst, err)
            if err > tolerance:
                failed.append(f"{path.stem} {aov}: {err:.2e}")
    print(f"{len(files)} renders, worst relative difference {worst:.2e} (tolerance {tolerance})")
    for line in failed:
        print("  differs:", line)
    return 1 if failed else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("save", help="render every built-in scene's AOVs into DIR")
    p.add_argument("dir", type=Path)
    p.add_argument("--rev", help="render this git commit's code instead of this checkout's")
    d = sub.add_parser("diff", help="compare two saved folders")
    d.add_argument("before", type=Path)
    d.add_argument("after", type=Path)
    d.add_argument("--tolerance", type=float, default=1e-5)
    args = parser.parse_args()
    if args.command == "save":
        save_rev(args.dir, args.rev) if args.rev else save(args.dir)
        return 0
    return diff(args.before, args.after, args.tolerance)


if __name__ == "__main__":
    sys.exit(main())
