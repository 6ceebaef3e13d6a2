"""--gi gathered: every cell of every cascade gathers the light that reaches it from a
tree of VPL clusters (radiance volume gathering; Papaioannou's Radiance Hints are the
published form). gpu/passes/gather_volume.py runs it, reference/gather.py is its oracle
and docs/gathered_volume.md derives it and records what was measured."""

from __future__ import annotations

from .. import cascades
from ..gpu.passes.gather_volume import EmitterMap, GatheredVolumePass, Occluders
from ..gpu.passes.geometry import GeometryPass, geometry_bytes
from ..gpu.volume import VEC4, LightVolume, VolumeTextures, volume_bytes
from .base import FrameInputs, GIMethod, VolumeLight

# The lookup reads the volume this far out along the surface normal [cells], by SH bands:
# the cell centres behind a surface hold light from the surface's own VPLs at grazing
# angles (docs/gathered_volume.md, "The lookup offset", "Three SH bands").
LOOKUP_OFFSET = {2: 0.5, 3: 0.25}
# True: the shade pass weighs the lookup's cells by the geometry volume between them and
# the point (shade.glsl VISIBLE_LOOKUP). Off: leak 0.2463 -> 0.2237, cornell 0.0811 ->
# 0.0784, atrium 0.3481 -> 0.3442 with it, but sunroom's indirect 0.116 -> 0.120, for 6%
# (cornell) to 21% (sunroom) of the frame (benchmarks/JOURNAL.md, "Atrium's lookup").
VISIBLE_LOOKUP = False


class Gathering(GIMethod):
    volumes_kind = "gathered_volumes"
    # The scene's triangles: surfels from the camera made cornell's light change 0.45% a
    # frame as the camera moved 3 cm, triangles 0.11% (docs/geometry_volume.md).
    geometry_default = "triangles"

    @classmethod
    def beyond(cls, lo, hi, camera) -> int:
        """Every cell gathers from every record, so no cascade is needed for reach: with
        the camera outside the scene, the one that covers it alone (cornell 0.0836 ->
        0.0811, glossy 0.1068 -> 0.1030, 19% fewer cells gathered on cornell). With the
        camera inside, the one beyond stays: atrium's far facade, read from it, went 0.77
        -> 0.60 of the path tracer's light without it (docs/gathered_volume.md, "Cascades")."""
        return cascades.BEYOND if cascades.inside(lo, hi, camera) else 0

    @classmethod
    def light_volume_bytes(cls, settings) -> int:
        return volume_bytes(settings.grid, settings.sh_bands)

    @classmethod
    def volume_bytes(cls, settings, cascades: int) -> int:
        """One cascade's scratch volume and a layer per cascade (twice with bounces > 1:
        the sums of the bounces), the geometry volumes; with bounces the emitter map and
        the camera's own geometry volume."""
        n, light = settings.grid, cls.light_volume_bytes(settings)
        geometry = geometry_bytes(n)
        per_cascade = light * (2 if settings.bounces > 1 else 1) + geometry
        bounces = 64 * (n + 1) ** 3 + geometry if settings.bounces > 1 else 0
        return light + VEC4 * n**3 + cascades * per_cascade + bounces

    def indirect(self, frame: FrameInputs, glossy: bool) -> VolumeLight:
        """The tree of the VPLs that see the whole scene (and of the camera patches lit by
        the lamps), then every cascade's cells from it, each into its layer. With bounces
        B > 1, bounce b + 1 gathers in the same way from the tree of what the coarsest
        cascade's surfaces (its geometry volume) reflect of bounce b, and each layer gets
        the sum of the B bounces."""
        r, s = self.renderer, self.renderer.settings
        ctx, grids, k = r.ctx, frame.grids, s.sh_bands
        offset, bounces = LOOKUP_OFFSET[k], s.bounces
        gather = r.resources.get("gathered", 0, lambda: GatheredVolumePass(ctx, r.programs))
        volumes = r.resources.get(
            "gathered_volumes",
            (s.grid, len(grids), k, bounces > 1),
            lambda: GatheredVolumes(ctx, r.programs, s.grid, len(grids), k, bounces > 1),
        )
        with r.timer("gather_tree"):
            gather.build(frame.scene_rsms() + ([frame.bounce] if frame.bounce else []))
            gather.mark(frame.gbuffer, grids, offset, frame.eye if glossy else None)
        geometry = self.geometry(len(grids)) if s.occlusion else None
        if geometry is not None:
            with r.timer("geometry"):
                for c in range(len(grids)):
                    self.build_geometry(geometry[c], frame, c, albedo=bounces > 1)
        # Bounces > 1 (the settings require occlusion: the geometry volumes exist) reflect
        # at the coarsest cascade's surfaces; from surfels, those that the camera sees from
        # its own volume (triangles hold every surface once).
        camera = None
        if bounces > 1 and self.geometry_source(s) == "surfels" and s.camera_surfels:
            with r.timer("geometry"):
                camera = r.resources.get(
                    "gathered_reflectors", s.grid, lambda: GeometryPass(ctx, r.programs, s.grid)
                )
                g = frame.gbuffer
                camera.run(grids[-1], [(g.position, g.normal, g.albedo)], [], albedo=True)
        if bounces > 1:
            with r.timer("gather_tree"):
                for held in [geometry[-1]] + ([camera] if camera else []):
                    gather.mark_occluders(held.albedo, grids[-1], len(grids) - 1)
        tree = gather
        for b in range(bounces):
            for c, grid in enumerate(grids):
                occluders = (
                    None
                    if geometry is None
                    else Occluders(geometry[c].occluders, geometry[-1].occluders, grids[-1])
                )
                timer = "gather_volume" if b == 0 else "gather_bounces"
                with r.timer(timer):
                    total = volumes.totals[c] if b > 0 else None
                    tree.gather(
                        grid, volumes.cell_light, c, occluders, total, gather.marks, surfaces=b == 0
                    )
                    if bounces == 1:
                        volumes.textures.upload(volumes.cell_light, c)
                    elif b == 0:
                        ctx.copy_buffer(volumes.totals[c].buffer, volumes.cell_light.buffer)
            if b < bounces - 1:
                # The coarsest cascade's light of this bounce is still in cell_light.
                with r.timer("gather_bounces"):
                    volumes.emitters.run(
                        grids[-1],
                        volumes.cell_light,
                        geometry[-1].occluders,
                        geometry[-1].albedo,
                        (camera.occluders, camera.albedo) if camera else None,
                        s.damping,
                    )
                    tree = r.resources.get(
                        "gathered_bounce", 0, lambda: GatheredVolumePass(ctx, r.programs)
                    )
                    tree.build([volumes.emitters])
        if bounces > 1:
            for c in range(len(grids)):
                volumes.textures.upload(volumes.totals[c], c)
        # The glossy march reads the same light at its far end: there are no steps here.
        seen = (
            None if geometry is None or not VISIBLE_LOOKUP else tuple(g.occluders for g in geometry)
        )
        return VolumeLight(
            volumes.textures, None, volumes.textures if glossy else None, offset, seen
        )


class GatheredVolumes:
    """One cascade's gathered light, and every cascade's as lookup textures; with more
    than one bounce also every cascade's sum of the bounces and the emitter map."""

    def __init__(self, ctx, programs, n: int, layers: int, bands: int, bounces: bool = False):
        self.cell_light = LightVolume(ctx, n, bands)
        self.textures = VolumeTextures(ctx, n, layers, bands)
        self.totals = [LightVolume(ctx, n, bands) for _ in range(layers)] if bounces else []
        self.emitters = EmitterMap(ctx, programs, n) if bounces else None

    def _made(self) -> list:
        return [self.cell_light, self.textures, *self.totals] + (
            [self.emitters] if self.emitters else []
        )

    @property
    def nbytes(self) -> int:
        return sum(v.nbytes for v in self._made())

    def release(self):
        for v in self._made():
            v.release()
