"""Seeded fuzzing of the scene loaders: mutated OBJ/MTL/PNG/glTF/GLB files (tests/
fuzz_inputs.py) load or fail with one InputError line; nothing else escapes, and no case
takes long (a 12000^2 map once took minutes). Load only, no rendering."""

import time
import warnings

import pytest
from fuzz_inputs import KINDS, mutate

from lpv.errors import InputError
from lpv.scene import load_scene


def _load(tmp_path, kind: str, seed: int) -> float:
    name, files = mutate(kind, seed)
    folder = tmp_path / f"{kind}-{seed}"
    folder.mkdir()
    for file, data in files.items():
        (folder / file).write_bytes(data)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no raw library warning either
        try:
            load_scene(folder / name)
        except InputError as exc:
            assert "\n" not in str(exc)
    return time.perf_counter() - t0


@pytest.mark.parametrize("kind", KINDS)
def test_mutated_files_raise_only_input_errors(tmp_path, kind):
    """80 cases per kind, 320 in all."""
    slowest = max(_load(tmp_path, kind, seed) for seed in range(80))
    assert slowest < 10.0


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS)
def test_many_more_mutated_files(tmp_path, kind):
    """1000 more cases per kind."""
    slowest = max(_load(tmp_path, kind, seed) for seed in range(80, 1080))
    assert slowest < 10.0
