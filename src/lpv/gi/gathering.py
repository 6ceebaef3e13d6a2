"""--gi gathered: every cell of every cascade gathers the light that reaches it from a
tree of VPL clusters (radiance volume gathering; Papaioannou's Radiance Hints are the
published form). gpu/passes/gather_volume.py runs it, reference/gather.py is its oracle
and docs/gathered_volume.md derives it and records what was measured."""

from __future__ import annotations

from ..errors import InputError
from ..gpu.passes.gather_volume import GatheredVolumePass, Occluders
from ..gpu.volume import LightVolume, VolumeTextures
from .base import FrameInputs, GIMethod, VolumeLight

# The lookup reads the volume this far out along the surface normal [cells], by SH bands:
# the cell centres behind a surface hold light from the surface's own VPLs at grazing
# angles (docs/gathered_volume.md, "Lookup offset").
LOOKUP_OFFSET = {2: 0.5, 3: 0.25}


class Gathering(GIMethod):
    volumes_kind = "gathered_volumes"

    def check(self, settings) -> None:
        super().check(settings)
        if settings.bounces > 1:
            raise InputError("gi gathered gathers one bounce: use --bounces 1 or --gi lpv")

    def indirect(self, frame: FrameInputs, glossy: bool) -> VolumeLight:
        """The tree of the VPLs that see the whole scene (and of the camera patches lit by
        the lamps), then every cascade's cells from it, each into its layer."""
        r, s = self.renderer, self.renderer.settings
        ctx, grids, k = r.ctx, frame.grids, s.sh_bands
        offset = LOOKUP_OFFSET[k]
        gather = r.resources.get("gathered", 0, lambda: GatheredVolumePass(ctx, r.programs))
        volumes = r.resources.get(
            "gathered_volumes",
            (s.grid, len(grids), k),
            lambda: GatheredVolumes(ctx, s.grid, len(grids), k),
        )
        with r.timer("gather_tree"):
            gather.build(frame.scene_rsms() + ([frame.bounce] if frame.bounce else []))
            gather.mark(frame.gbuffer, grids, offset, frame.eye if glossy else None)
        geometry = self.geometry(len(grids)) if s.occlusion else None
        if geometry is not None:
            with r.timer("geometry"):
                for c in range(len(grids)):
                    self.build_geometry(geometry[c], frame, c)
        for c, grid in enumerate(grids):
            occluders = (
                None
                if geometry is None
                else Occluders(geometry[c].occluders, geometry[-1].occluders, grids[-1])
            )
            with r.timer("gather_volume"):
                gather.gather(grid, volumes.cell_light, c, occluders)
                volumes.textures.upload(volumes.cell_light, c)
        # The glossy march reads the same light at its far end: there are no steps here.
        return VolumeLight(volumes.textures, None, volumes.textures if glossy else None, offset)


class GatheredVolumes:
    """One cascade's gathered light, and every cascade's as lookup textures."""

    def __init__(self, ctx, n: int, layers: int, bands: int = 3):
        self.cell_light = LightVolume(ctx, n, bands)
        self.textures = VolumeTextures(ctx, n, layers, bands)

    @property
    def nbytes(self) -> int:
        return self.cell_light.nbytes + self.textures.nbytes

    def release(self):
        self.cell_light.release()
        self.textures.release()
