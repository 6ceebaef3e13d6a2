"""Indirect-light methods behind one interface (base.GIMethod): the renderer asks the
method named by Settings.gi where its volumes go, runs it, and shades with what it made.

    lpv         propagation.Propagation: inject the VPLs, propagate cell to cell (the seed's method)
    gathered    gathering.Gathering: every cell gathers from a tree of VPL clusters
    rsm-gather  yardsticks.RSMGather: every pixel gathers from the VPLs (slow, no grid)
    none        yardsticks.NoIndirect: direct light only
"""

from __future__ import annotations

from .base import FrameInputs, GIMethod, VolumeLight
from .gathering import Gathering
from .propagation import Propagation
from .yardsticks import NoIndirect, RSMGather

METHODS: dict[str, type[GIMethod]] = {
    "lpv": Propagation,
    "gathered": Gathering,
    "rsm-gather": RSMGather,
    "none": NoIndirect,
}

__all__ = ["METHODS", "FrameInputs", "GIMethod", "VolumeLight"]
