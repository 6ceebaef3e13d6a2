"""All renderer knobs in one validated dataclass. Each field's metadata (lpv/settings_spec.py)
holds its help text, flag, range and viewer control: the command line (lpv/settings_cli.py),
the checks below and the viewer's panel are made from it."""

from __future__ import annotations

import re
from dataclasses import dataclass

from .errors import InputError
from .settings_spec import Checkbox, Combo, Slider, kind, option, options

# A 256^3 volume is 805 MB per buffer; the renderer also checks the driver's storage
# buffer limit (GL_MAX_SHADER_STORAGE_BLOCK_SIZE), which is usually lower.
MAX_GRID = 256
MAX_IMAGE_SIDE = 16384
MAX_MAP = 8192
MAX_LIGHTS = 1 << 20  # unshadowed point lights per frame: 32 MiB of lamp buffer
MAX_STEPS_PER_CELL = 4  # iterations at most 4 x the grid
MAX_CASCADES = 8  # also the length of the shaders' cascade arrays (gpu/volume.py)
SHADOW_CASCADES = 2  # docs/direct_light.md#sun-shadow-cascades
# Indirect light (lpv/gi, whose METHODS has each one's class): what each does, for --help.
GI_HELP = {
    "lpv": "propagated cell to cell",
    "gathered": "cells gather from the VPLs",
    "rsm-gather": "per pixel, slow",
    "none": "",
}
KERNEL_HELP = {"beam": "", "paper": "cosine lobe about each face's normal, as the I3D paper"}
GI_MODES = tuple(GI_HELP)
KERNELS = tuple(KERNEL_HELP)
GEOMETRY_HELP = {
    "triangles": "the scene's triangles, drawn into each cascade's cells",
    "surfels": "the RSMs' and the camera's surfels, as the I3D paper",
}
GEOMETRY_SOURCES = tuple(GEOMETRY_HELP)


def parse_size(text: str) -> tuple[int, int]:
    """'640x360' -> (640, 360)."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", str(text))
    if not m:
        raise InputError(f"size {text!r} is not WIDTHxHEIGHT (e.g. 640x360)")
    return int(m.group(1)), int(m.group(2))


@dataclass(frozen=True)
class Settings:
    # Both from --size WIDTHxHEIGHT (its default is each command's own).
    width: int = option(640, "image width", flag="--size", low=1, high=MAX_IMAGE_SIDE)
    height: int = option(360, "image height", flag="--size", low=1, high=MAX_IMAGE_SIDE)
    grid: int = option(
        32,
        "cells per side of the volume",
        low=2,
        high=MAX_GRID,
        panel=Combo((8, 16, 24, 32, 48, 64), "{}^3"),
    )
    # Propagation steps; light moves at most one cell per step. None: as many as the grid
    # has cells per side, so that light can cross the whole volume. (CryEngine's 8 steps carry light
    # only 8 cells: in a 32^3 grid fitted to the Cornell box the ceiling then gets none.)
    iterations: int | None = option(
        None,
        "propagation steps",
        auto="the grid size",
        low=0,
        panel=Slider(high=lambda s: 2 * s.grid),
    )
    # Reflective shadow map side: rsm^2 VPLs per light.
    rsm: int = option(
        256,
        "RSM side in texels",
        low=1,
        high=MAX_MAP,
        label="RSM",
        panel=Combo((64, 128, 256, 512, 1024), "{}^2"),
    )
    # The shadow map side for direct light.
    shadow_map: int = option(1024, "shadow map side", low=1, high=MAX_MAP, words="shadow map")
    # A sun's shadow maps (each shadow_map^2): cascades fitted to slices of the camera's
    # view (lpv/shadow_cascades.py), or 0: one map over the whole scene.
    shadow_cascades: int = option(
        SHADOW_CASCADES,
        "shadow maps of shadow-map^2 per sun, fitted to the view; 0: one over the whole scene",
        low=0,
        high=MAX_CASCADES,
        words="shadow cascades",
    )
    exposure: float | None = option(
        None,
        "tone-mapping exposure",
        auto="the scene's, else metered from the frame",
        low=0,
        above=True,
        panel=Slider(low=0.05, high=32.0, log=True),
    )
    # Indirect light (lpv/gi): "lpv" (the propagation volume), "gathered" (every cell
    # gathers from a tree of VPL clusters), "rsm-gather" (every pixel gathers from
    # gather_vpls^2 VPLs per light, at most rsm^2, without visibility: slow, a yardstick)
    # or "none".
    gi: str = option("gathered", "indirect light", choices=GI_HELP, label="GI", panel=Combo())
    # The propagation's kernel: "beam" (each face's flux goes on along its direction) or
    # "paper" (re-emitted as a cosine lobe about the face's normal, as the I3D paper has it).
    kernel: str = option("beam", "propagation kernel", choices=KERNEL_HELP, panel=Combo())
    # SH bands of the gathered volume: 2 (4 coefficients per colour) or 3 (9: sharper
    # directional light, 2.3x the volume's memory; docs/gathered_volume.md).
    sh_bands: int = option(
        3,
        "SH bands of the gathered volume (the propagation always carries 2)",
        low=2,
        high=3,
        words="sh bands",
        label="SH bands",
        panel=Combo((2, 3)),
    )
    gather_vpls: int = option(
        64, "rsm-gather: N^2 VPLs per light (N at most the RSM side)", low=1, metavar="N"
    )
    # Fuzzy occlusion: propagation through a geometry volume built from the RSM and camera
    # surfels. Damping: the lookup attenuates light whose irradiance grows towards the back
    # of the surface (light from behind it, or the surface's own light).
    occlusion: bool = option(
        True, "propagate through free space (no geometry volume)", panel=Checkbox()
    )
    damping: bool = option(
        True,
        "no damping of light from behind in the lookup",
        panel=Checkbox(same_line=True),
    )
    # Bounces of indirect light: 1 is the paper's single bounce (light from the VPLs); B > 1
    # also reflects the light that the geometry volume blocks (needs occlusion), bounce by
    # bounce: each bounce's reflected light propagates as the VPLs' does, so that exactly B
    # are in, at B times the propagation's cost.
    bounces: int = option(
        1,
        "indirect bounces; more reflect occluded light, bounce by bounce (compare: also "
        "the reference's)",
        low=1,
        panel=Slider(high=4),
    )
    # What the geometry volume is built from: "triangles", the scene's own, drawn into each
    # cascade's cells (gpu/passes/geometry.py voxelize: complete, and the same from any
    # camera), or "surfels", the RSMs' and the camera's (the paper's: what neither sees is
    # missing, and what the camera sees changes as it moves). None: the GI method's
    # (GIMethod.geometry_default; docs/geometry_volume.md, "From the scene's triangles").
    geometry: str | None = option(
        None,
        "geometry volume source",
        auto="triangles for gathered, surfels for lpv",
        choices=GEOMETRY_HELP,
        panel=Combo((None, *GEOMETRY_SOURCES)),
    )
    # With surfels: the geometry volume also from the camera's G-buffer surfels (the paper's
    # way: geometry the light does not see is known too). Off: from the RSMs alone
    # (lpv/tooling/stability.py measures the flicker of both).
    camera_surfels: bool = option(
        True, "build the geometry volume from the RSMs alone, not the camera's view"
    )
    # Cascades: nested camera-centred volumes, finest first, each half the extent of the
    # next, snapped to whole cells (lpv/cascades.py). 0: one volume fitted to the scene's
    # bounds that does not follow the camera. None: 4 when the camera is inside the scene's
    # bounds, else 2, the coarsest twice the scene's size (cascades.default_count); the
    # gathered volume, which needs no reach beyond the scene, 1 with the camera outside.
    # cascade_extent [m]: the coarsest cascade's side (None: twice the whole scene's, with
    # its spare cells). snap False lets the grids move with the camera by
    # fractions of a cell (only to measure what snapping prevents: flicker).
    cascades: int | None = option(
        None,
        "nested camera-centred volumes; 0: one volume fitted to the scene",
        auto="4 with the camera inside the scene's bounds, else 2 (gathered: 1)",
        low=0,
        high=MAX_CASCADES,
        panel=Slider(high=4),
    )
    cascade_extent: float | None = option(
        None,
        "side of the coarsest cascade [scene units]",
        auto="twice the scene",
        low=0,
        above=True,
        words="cascade extent",
    )
    snap: bool = option(
        True,
        "let the cascades move by fractions of a cell (shows the flicker snapping prevents)",
    )
    # Glossy reflections of materials with roughness < 1 or metallic > 0: their specular
    # lobe's indirect light, marched for through the volume (gpu/shaders/glossy.glsl).
    # False: only their diffuse part gets indirect light (their direct light keeps its
    # specular highlight: that is the material, not the feature).
    glossy: bool = option(
        True,
        "no glossy reflections from the volume (glossy materials keep their diffuse "
        "indirect light and their direct highlights)",
        panel=Checkbox(),
    )
    # The most unshadowed point lights (PointLight(shadows=False)) a frame uses, the
    # brightest first (lpv/lamp_set.py); the rest are left out of injection and direct light.
    max_lights: int = option(
        4096,
        "most unshadowed point lights per frame, brightest first",
        low=0,
        high=MAX_LIGHTS,
        words="max lights",
    )
    # Their direct light stops where it would add less than this to the displayed (linear,
    # exposed) value of a white surface: the range the tiled pass culls by (lpv/lamp_set.py).
    # 0: no cut-off, the unbounded 1/d^2 of a path tracer (every lamp in every tile).
    # 1e-3 is a third of an 8-bit sRGB step at the dark end (1 / 255 / 12.92 = 3.0e-3).
    light_cutoff: float = option(
        1e-3,
        "displayed value below which an unshadowed point light's direct light is cut off; "
        "0: unbounded 1/d^2, as a path tracer",
        low=0,
        words="light cutoff",
    )
    # What of their light goes into the volume. True: their first bounce, the flux each
    # G-buffer patch reflects of their light, injected as VPLs (only surfaces the camera
    # sees reflect it, so the bounce is too dark: lamps 0.15-0.26 of the path tracer's
    # indirect per region). False: the lamps themselves, as SH of their intensity (the
    # slides' massive lighting). The volume then carries their emitted light, which the
    # shading reads as indirect although the tiled pass has already added it as direct:
    # their light counts twice, at cell resolution the second time (per region 0.20-0.99
    # of the path tracer's indirect, in the wrong places: where the direct light is).
    lamp_bounce: bool = option(
        True,
        "inject the unshadowed lamps themselves into the volume (the slides' massive "
        "lighting; their light then also counts as indirect), not their first bounce off "
        "the visible surfaces",
        flag="--inject-lamps",
    )
    # Edge antialiasing: the geometry drawn again at 2 x 2 samples per pixel, and the pixels
    # whose samples lie on other surfaces than their own take those surfaces' light from
    # their neighbours (gpu/passes/edge_resolve.py; docs/antialiasing.md).
    edge_aa: bool = option(
        True,
        "no edge antialiasing (one sample per pixel)",
        panel=Checkbox(),
    )
    # Supersampling: render at ssaa x ssaa the resolution and box-filter every AOV down
    # (lpv/supersample.py); 1: one sample at each pixel's centre.
    ssaa: int = option(
        1,
        "supersample: render at N x N the size and box-filter every AOV down",
        low=1,
        metavar="N",
    )

    def __post_init__(self):
        def check(ok, message):
            if not ok:
                raise InputError(message)

        # Types and choices, then ranges, from each field's Option (lpv/settings_spec.py).
        for f, o in options(Settings):
            value, what, t = getattr(self, f.name), o.words or f.name, kind(f)
            if value is None and f.default is None:
                continue
            if t == "bool":
                check(isinstance(value, bool), f"{what} must be True or False")
            elif t == "int":
                check(
                    isinstance(value, int) and not isinstance(value, bool),
                    f"{f.name} must be an integer, got {value!r}",
                )
            elif t == "float":
                check(
                    isinstance(value, (int, float)) and not isinstance(value, bool),
                    f"{what} must be a number, got {value!r}",
                )
            elif o.choices:
                check(
                    value in tuple(o.choices),
                    f"{f.name} {value!r} is not one of {', '.join(o.choices)}",
                )
        check(
            1 <= self.width <= MAX_IMAGE_SIDE and 1 <= self.height <= MAX_IMAGE_SIDE,
            f"image size {self.width}x{self.height} must be between 1 and {MAX_IMAGE_SIDE} "
            "per side",
        )
        for f, o in options(Settings):
            value = getattr(self, f.name)
            if value is not None and o.range_text():
                finite = "a finite number " if kind(f) == "float" else ""
                check(
                    o.contains(value),
                    f"{o.words or f.name} must be {finite}{o.range_text()}, got {value!r}",
                )
        # Light moves a cell a step: past 4 x the grid it has crossed the volume 4 times over.
        check(
            self.iterations is None or self.iterations <= MAX_STEPS_PER_CELL * self.grid,
            f"iterations {self.iterations} is more than {MAX_STEPS_PER_CELL} x the grid "
            f"({MAX_STEPS_PER_CELL * self.grid})",
        )
        check(
            self.bounces == 1 or self.occlusion,
            "bounces above 1 need occlusion: light is reflected where the geometry volume "
            "blocks it",
        )
        check(
            max(self.width, self.height) * self.ssaa <= MAX_IMAGE_SIDE,
            f"ssaa {self.ssaa} at {self.width}x{self.height} renders more than "
            f"{MAX_IMAGE_SIDE} pixels per side",
        )

    @property
    def steps(self) -> int:
        """The propagation steps actually run."""
        return self.grid if self.iterations is None else self.iterations

    @property
    def size(self) -> tuple[int, int]:
        return self.width, self.height

    @property
    def propagates(self) -> bool:
        """Whether the indirect light is the propagation volume's (gi "lpv"), the one method
        that runs `steps` iterations."""
        return self.gi == "lpv"

    def exposure_for(self, scene) -> float | None:
        """The exposure this frame uses: --exposure, else the scene's own; None: automatic
        (metered from the frame, lpv/exposure.py)."""
        return self.exposure if self.exposure is not None else scene.exposure
