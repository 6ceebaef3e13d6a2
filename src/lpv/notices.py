"""One-line warnings: `lpv: warning: ...` on stderr, at most once per distinct cause.

warn() prints a message once per `cause` (the message itself where none is given). Within
one_line_warnings() (every CLI run), Python warnings from the libraries lpv uses (numpy,
PIL, trimesh) go the same way: their first line, once per category and text, never the
multi-line form with a source line."""

from __future__ import annotations

import sys
import warnings
from contextlib import contextmanager

_seen: set = set()
NUMPY_FP = r"(overflow|invalid value|divide by zero|underflow) encountered"


def warn(message: str, cause=None) -> None:
    key = message if cause is None else cause
    if key in _seen:
        return
    _seen.add(key)
    text = str(message).strip().splitlines()[0] if str(message).strip() else "warning"
    print(f"lpv: warning: {text}", file=sys.stderr)


def _show(message, category, filename, lineno, file=None, line=None) -> None:
    text = (str(message).strip().splitlines() or [""])[0]
    warn(f"{text} ({category.__name__})", cause=(category, str(message)))


@contextmanager
def one_line_warnings():
    """Python warnings as one line per distinct cause; the causes seen start afresh."""
    _seen.clear()
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        # numpy's floating-point warnings: the inputs that cause them are rejected or
        # repaired with their own line (scene/validate.py, cascades.place), so the raw
        # warning only repeats it, pointing into lpv's source.
        warnings.filterwarnings("ignore", NUMPY_FP, RuntimeWarning)
        warnings.showwarning = _show
        yield
