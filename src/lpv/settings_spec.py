"""What each Settings field means, written once in its metadata: its help text, flag, range,
choices and viewer control. The command line (lpv/settings_cli.py), the checks of
Settings.__post_init__ and the viewer's panel (lpv/viewer/panel.py) are generated from it.

    grid: int = option(32, "cells per side of the volume", low=2, high=MAX_GRID,
                       panel=Combo((8, 16, 32), "{}^3"))
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Combo:
    """A drop-down: `values` (the option's choices where empty), each labelled fmt.format(v)."""

    values: tuple = ()
    fmt: str = "{}"


@dataclass(frozen=True)
class Slider:
    """A slider over the option's range, narrowed to [low, high] where they are given; `high`
    may be a function of the Settings (iterations: up to twice the grid)."""

    low: float | None = None
    high: float | Callable | None = None
    log: bool = False


@dataclass(frozen=True)
class Checkbox:
    same_line: bool = False  # beside the control before it


@dataclass(frozen=True)
class Option:
    """One setting. `help` is argparse's; the generated text adds the default (argparse's
    %(default)s), or `auto` where the default is None, or the choices. A bool's `flag` sets
    the opposite of its default (--no-occlusion). low/high bound numbers (inclusive; low is
    exclusive where `above`), checked by Settings and spanned by the panel's sliders."""

    help: str
    flag: str = ""  # "": --the-field-name, or --no-the-field-name for a bool that is on
    auto: str = ""  # what None, the default, means
    choices: dict | None = None  # value -> what it does ("" for nothing to say)
    low: float | None = None
    high: float | None = None
    above: bool = False
    metavar: str | None = None
    words: str = ""  # the field in error messages ("shadow map"; "": its name)
    label: str = ""  # the panel's label ("": the field's name)
    panel: Combo | Slider | Checkbox | None = None

    def range_text(self) -> str:
        """'between 1 and 8192', 'at least 1', 'above 0' ('' for no bounds)."""
        if self.low is not None and self.high is not None:
            return f"between {self.low} and {self.high}"
        if self.low is not None:
            return f"{'above' if self.above else 'at least'} {self.low}"
        return f"at most {self.high}" if self.high is not None else ""

    def contains(self, value) -> bool:
        low_ok = self.low is None or (value > self.low if self.above else value >= self.low)
        return low_ok and (self.high is None or value <= self.high) and math.isfinite(value)


def option(default, help: str, **spec):
    """A dataclass field with its Option in the metadata."""
    return dataclasses.field(default=default, metadata={"option": Option(help, **spec)})


def options(cls) -> list[tuple[dataclasses.Field, Option]]:
    """(field, Option) of each field of the dataclass `cls`, in declaration order."""
    return [(f, f.metadata["option"]) for f in dataclasses.fields(cls)]


def kind(f: dataclasses.Field) -> str:
    """'int', 'float', 'bool' or 'str': the field's type without its '| None'."""
    return str(f.type).split("|")[0].strip()
