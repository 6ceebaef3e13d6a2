"""Face indices of an OBJ file, checked before trimesh reads it: OBJ counts from 1, and
trimesh turns an index 0 into the last vertex without a word (it does raise for indices
beyond the vertices). numpy over the file's bytes, not a Python loop over its faces.
"""

from __future__ import annotations

import numpy as np


def _table(chars: bytes) -> np.ndarray:
    """A lookup table byte -> whether it is one of `chars` (faster than np.isin)."""
    table = np.zeros(256, bool)
    table[np.frombuffer(chars, np.uint8)] = True
    return table


_BEFORE = _table(b" \t/")  # what precedes an index in a face corner
_AFTER = _table(b" \t/\r\n#")  # and what follows it
_BLANK = _table(b" \t")


def check_obj_indices(data: bytes) -> None:
    """Raise ValueError if a face statement ("f ..." at the start of a line) of the OBJ text
    `data` has an index 0."""
    text = np.frombuffer(b"\n" + data + b"\n", np.uint8)
    # A lone "0" between separators; vertex coordinates look the same, the line decides.
    hits = 1 + np.flatnonzero((text[1:-1] == ord("0")) & _BEFORE[text[:-2]] & _AFTER[text[2:]])
    if not len(hits):
        return
    newlines = np.flatnonzero(text == ord("\n"))
    starts = newlines[np.searchsorted(newlines, hits) - 1] + 1
    on_face = (text[starts] == ord("f")) & _BLANK[text[starts + 1]]
    # Left: zeros in face statements, none in a valid file but for a comment after one.
    for start, hit in zip(starts[on_face], hits[on_face]):
        if b"#" not in bytes(text[start:hit]):
            raise ValueError("a face has index 0 (OBJ indices start at 1)")
