"""The methods that compare: no indirect light, and the per-pixel RSM gather."""

from __future__ import annotations

from ..gpu.passes.gather import GatherPass
from .base import FrameInputs, GIMethod


class NoIndirect(GIMethod):
    """Direct light only."""

    volume = False
    lamp_bounce = False

    def check(self, settings) -> None:
        pass

    @classmethod
    def place(cls, lo, hi, camera, settings) -> list:
        return []

    def indirect(self, frame: FrameInputs, glossy: bool):
        return None


class RSMGather(NoIndirect):
    """Every pixel gathers from gather_vpls^2 VPLs per light view, without visibility
    (gpu/passes/gather.py): slow, a yardstick for the grid's error."""

    def shade(self, frame: FrameInputs, light, table, eye):
        r, s = self.renderer, self.renderer.settings
        side = min(s.gather_vpls, s.rsm)
        final = r.resources.get(
            "gather", (s.size, side), lambda: GatherPass(r.ctx, r.programs, s.size, side)
        )
        with r.timer("gather"):
            final.run(frame.gbuffer, frame.direct.radiance, frame.rsms)
        return final
