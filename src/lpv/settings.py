"""All renderer knobs in one validated dataclass."""

from __future__ import annotations

import re
from dataclasses import dataclass

from .errors import InputError

# A 256^3 volume is 805 MB per buffer; the renderer also checks the driver's storage
# buffer limit (GL_MAX_SHADER_STORAGE_BLOCK_SIZE), which is usually lower.
MAX_GRID = 256
MAX_IMAGE_SIDE = 16384
MAX_MAP = 8192
MAX_LIGHTS = 1 << 20  # unshadowed point lights per frame: 32 MiB of lamp buffer
MAX_STEPS_PER_CELL = 4  # iterations at most 4 x the grid
MAX_CASCADES = 8  # also the length of the shaders' cascade arrays (gpu/volume.py)
GI_MODES = ("lpv", "gathered", "rsm-gather", "none")  # lpv.gi.METHODS has each one's class
KERNELS = ("beam", "paper")
SHADOW_CASCADES = 2  # docs/direct_light.md#sun-shadow-cascades


def parse_size(text: str) -> tuple[int, int]:
    """'640x360' -> (640, 360)."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", str(text))
    if not m:
        raise InputError(f"size {text!r} is not WIDTHxHEIGHT (e.g. 640x360)")
    return int(m.group(1)), int(m.group(2))


@dataclass(frozen=True)
class Settings:
    width: int = 640
    height: int = 360
    grid: int = 32  # cells per side of the light volume
    # Propagation steps; light moves at most one cell per step. None: as many as the grid
    # has cells per side, so that light can cross the whole volume. (CryEngine's 8 steps carry light
    # only 8 cells: in a 32^3 grid fitted to the Cornell box the ceiling then gets none.)
    iterations: int | None = None
    rsm: int = 256  # reflective shadow map side: rsm^2 VPLs per light
    shadow_map: int = 1024  # shadow map side for direct light
    # A sun's shadow maps (each shadow_map^2): cascades fitted to slices of the camera's
    # view (lpv/shadow_cascades.py), or 0: one map over the whole scene.
    shadow_cascades: int = SHADOW_CASCADES
    exposure: float | None = None  # None: the scene's own exposure
    # Indirect light (lpv/gi): "lpv" (the propagation volume), "gathered" (every cell
    # gathers from a tree of VPL clusters), "rsm-gather" (every pixel gathers from
    # gather_vpls^2 VPLs per light, at most rsm^2, without visibility: slow, a yardstick)
    # or "none".
    gi: str = "gathered"
    # The propagation's kernel: "beam" (each face's flux goes on along its direction) or
    # "paper" (re-emitted as a cosine lobe about the face's normal, as the I3D paper has it).
    kernel: str = "beam"
    gather_vpls: int = 64
    # Fuzzy occlusion: propagation through a geometry volume built from the RSM and camera
    # surfels. Damping: the lookup attenuates light whose irradiance grows towards the back
    # of the surface (light from behind it, or the surface's own light).
    occlusion: bool = True
    damping: bool = True
    # Bounces of indirect light: 1 is the paper's single bounce (light from the VPLs); B > 1
    # also reflects the light that the geometry volume blocks (needs occlusion), bounce by
    # bounce: each bounce's reflected light propagates as the VPLs' does, so that exactly B
    # are in, at B times the propagation's cost.
    bounces: int = 1
    # The geometry volume also from the camera's G-buffer surfels (the paper's way: geometry
    # the light does not see is known too). Off: from the RSMs alone (lpv/tooling/stability.py
    # measures the flicker of both; splatted, the camera's add little).
    camera_surfels: bool = True
    # Cascades: nested camera-centred volumes, finest first, each half the extent of the
    # next, snapped to whole cells (lpv/cascades.py). 0: one volume fitted to the scene's
    # bounds that does not follow the camera. None: 4 when the camera is inside the scene's
    # bounds, else 2, the coarsest twice the scene's size (cascades.default_count).
    # cascade_extent [m]: the coarsest cascade's side (None: twice the whole scene's, with
    # its spare cells). snap False lets the grids move with the camera by
    # fractions of a cell (only to measure what snapping prevents: flicker).
    cascades: int | None = None
    cascade_extent: float | None = None
    snap: bool = True
    # Glossy reflections of materials with roughness < 1 or metallic > 0: their specular
    # lobe's indirect light, marched for through the volume (gpu/shaders/glossy.glsl).
    # False: only their diffuse part gets indirect light (their direct light keeps its
    # specular highlight: that is the material, not the feature).
    glossy: bool = True
    # The most unshadowed point lights (PointLight(shadows=False)) a frame uses, the
    # brightest first (lpv/lamp_set.py); the rest are left out of injection and direct light.
    max_lights: int = 4096
    # Their direct light stops where it would add less than this to the displayed (linear,
    # exposed) value of a white surface: the range the tiled pass culls by (lpv/lamp_set.py).
    # 0: no cut-off, the unbounded 1/d^2 of a path tracer (every lamp in every tile).
    # 1e-3 is a third of an 8-bit sRGB step at the dark end (1 / 255 / 12.92 = 3.0e-3).
    light_cutoff: float = 1e-3
    # What of their light goes into the volume. True: their first bounce, the flux each
    # G-buffer patch reflects of their light, injected as VPLs (only surfaces the camera
    # sees reflect it, so the bounce is too dark: lamps 0.15-0.26 of the path tracer's
    # indirect per region). False: the lamps themselves, as SH of their intensity (the
    # slides' massive lighting). The volume then carries their emitted light, which the
    # shading reads as indirect although the tiled pass has already added it as direct:
    # their light counts twice, at cell resolution the second time (per region 0.20-0.99
    # of the path tracer's indirect, in the wrong places: where the direct light is).
    lamp_bounce: bool = True
    # Supersampling: render at ssaa x ssaa the resolution and box-filter every AOV down
    # (lpv/supersample.py); 1: one sample at each pixel's centre.
    ssaa: int = 1

    def __post_init__(self):
        def check(ok, message):
            if not ok:
                raise InputError(message)

        for name in (
            "width",
            "height",
            "grid",
            "iterations",
            "rsm",
            "shadow_map",
            "bounces",
            "cascades",
            "max_lights",
            "ssaa",
            "shadow_cascades",
        ):
            value = getattr(self, name)
            check(
                value is None
                and name in ("iterations", "cascades")
                or isinstance(value, int)
                and not isinstance(value, bool),
                f"{name} must be an integer, got {value!r}",
            )
        check(
            1 <= self.width <= MAX_IMAGE_SIDE and 1 <= self.height <= MAX_IMAGE_SIDE,
            f"image size {self.width}x{self.height} must be between 1 and {MAX_IMAGE_SIDE} "
            "per side",
        )
        check(self.grid >= 2, f"grid {self.grid} is too small: at least 2 cells per side")
        check(
            self.grid <= MAX_GRID,
            f"grid {self.grid} is too large: at most {MAX_GRID} cells per side",
        )
        check(
            self.iterations is None or self.iterations >= 0,
            f"iterations must be >= 0, got {self.iterations}",
        )
        # Light moves a cell a step: past 4 x the grid it has crossed the volume 4 times over.
        check(
            self.iterations is None or self.iterations <= MAX_STEPS_PER_CELL * self.grid,
            f"iterations {self.iterations} is more than {MAX_STEPS_PER_CELL} x the grid "
            f"({MAX_STEPS_PER_CELL * self.grid})",
        )
        check(1 <= self.rsm <= MAX_MAP, f"rsm {self.rsm} must be between 1 and {MAX_MAP}")
        check(
            1 <= self.shadow_map <= MAX_MAP,
            f"shadow map {self.shadow_map} must be between 1 and {MAX_MAP}",
        )
        check(
            self.exposure is None or 0 < self.exposure < float("inf"),
            f"exposure must be a positive finite number, got {self.exposure!r}",
        )
        check(
            isinstance(self.occlusion, bool) and isinstance(self.damping, bool),
            "occlusion and damping must be True or False",
        )
        check(self.bounces >= 1, f"bounces must be at least 1, got {self.bounces}")
        check(
            self.bounces == 1 or self.occlusion,
            "bounces above 1 need occlusion: light is reflected where the geometry volume "
            "blocks it",
        )
        check(
            self.cascades is None or 0 <= self.cascades <= MAX_CASCADES,
            f"cascades must be between 0 and {MAX_CASCADES}, got {self.cascades}",
        )
        check(
            0 <= self.shadow_cascades <= MAX_CASCADES,
            f"shadow cascades must be between 0 and {MAX_CASCADES}, got {self.shadow_cascades}",
        )
        check(
            self.cascade_extent is None
            or (
                isinstance(self.cascade_extent, (int, float))
                and 0 < self.cascade_extent < float("inf")
            ),
            f"cascade extent must be a positive length, got {self.cascade_extent!r}",
        )
        check(
            isinstance(self.snap, bool)
            and isinstance(self.camera_surfels, bool)
            and isinstance(self.lamp_bounce, bool),
            "snap, camera_surfels and lamp_bounce must be True or False",
        )
        check(isinstance(self.glossy, bool), "glossy must be True or False")
        check(
            0 <= self.max_lights <= MAX_LIGHTS,
            f"max lights must be between 0 and {MAX_LIGHTS}, got {self.max_lights}",
        )
        check(
            isinstance(self.light_cutoff, (int, float))
            and not isinstance(self.light_cutoff, bool)
            and 0 <= self.light_cutoff < float("inf"),
            f"light cutoff must be a non-negative number, got {self.light_cutoff!r}",
        )
        check(self.ssaa >= 1, f"ssaa must be at least 1, got {self.ssaa}")
        check(
            max(self.width, self.height) * self.ssaa <= MAX_IMAGE_SIDE,
            f"ssaa {self.ssaa} at {self.width}x{self.height} renders more than "
            f"{MAX_IMAGE_SIDE} pixels per side",
        )
        check(self.gi in GI_MODES, f"gi {self.gi!r} is not one of {', '.join(GI_MODES)}")
        check(self.kernel in KERNELS, f"kernel {self.kernel!r} is not one of {', '.join(KERNELS)}")
        check(
            isinstance(self.gather_vpls, int) and self.gather_vpls >= 1,
            f"gather_vpls must be a positive integer, got {self.gather_vpls!r}",
        )

    @property
    def steps(self) -> int:
        """The propagation steps actually run."""
        return self.grid if self.iterations is None else self.iterations

    @property
    def size(self) -> tuple[int, int]:
        return self.width, self.height

    def exposure_for(self, scene) -> float | None:
        """The exposure this frame uses: --exposure, else the scene's own; None: automatic
        (metered from the frame, lpv/exposure.py)."""
        return self.exposure if self.exposure is not None else scene.exposure
