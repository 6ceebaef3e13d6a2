"""Coverage-guided fuzzing of the scene loaders with atheris (libFuzzer): `make fuzz`.

Each input picks a seed file set (tests/fuzz_inputs.py: OBJ+MTL+PNG, glTF with an external
buffer and image, glTF with a data URI, GLB) and a file of it, and replaces that file with
the fuzzer's bytes; the scene is then loaded. InputError is the expected failure; any other
exception is a finding (libFuzzer saves the input as crash-*). Extra arguments go to
libFuzzer, e.g. -max_total_time=60 -runs=100000 corpus_dir/."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

try:
    import atheris
except ImportError:
    sys.exit(
        "make fuzz needs atheris (pip install atheris, or '.[fuzz]'); it did not import "
        "on this Python"
    )

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

with atheris.instrument_imports(include=["lpv"]):
    from lpv.errors import InputError
    from lpv.scene import load_scene

from fuzz_inputs import KINDS, seeds

SEEDS = seeds()
FOLDER = Path(tempfile.mkdtemp(prefix="lpv-fuzz-"))


def one_input(data: bytes) -> None:
    if len(data) < 2:
        return
    name, files = SEEDS[KINDS[data[0] % len(KINDS)]]
    target = sorted(files)[data[1] % len(files)]
    for file, content in files.items():
        (FOLDER / file).write_bytes(data[2:] if file == target else content)
    try:
        load_scene(FOLDER / name)
    except InputError as exc:
        if "\n" in str(exc):
            raise AssertionError(f"a multi-line error: {exc!r}") from None
    finally:
        for file in files:
            (FOLDER / file).unlink()


def main() -> None:
    limited = any(a.startswith(("-max_total_time", "-runs")) for a in sys.argv)
    args = sys.argv + ([] if limited else ["-max_total_time=60"])
    atheris.Setup(args, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
