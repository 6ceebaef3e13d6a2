"""Scene description: plain numpy data, no GPU state.

World space is right-handed with +y up, lengths in metres (any consistent unit works:
only ratios of lengths to the grid's cell size matter).

Units of the lights (the same quantities Mitsuba 3's emitters take):
- DirectionalLight.irradiance: W/m^2 on a surface perpendicular to the light.
- SpotLight.intensity: W/sr on the axis; off axis it is scaled by Mitsuba's `spot` falloff
  (1 inside beam_width, linear in angle down to 0 at cutoff_angle).
- PointLight.intensity: W/sr in every direction (Mitsuba's `point`); its flux is 4 pi I.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _vec3(v, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be three finite numbers, got {v!r}")
    return a


def _unit(v, name: str) -> np.ndarray:
    a = _vec3(v, name)
    n = np.linalg.norm(a)
    if n == 0.0:
        raise ValueError(f"{name} must not be the zero vector")
    return a / n


@dataclass(eq=False)
class Material:
    """Diffuse material: linear RGB albedo times an optional base-colour texture, with an
    optional alpha mask.

    `texture` is linear RGB float32 (H, W, 3) with row 0 at v = 1 (the top of the image
    file), as glTF and OBJ store images; sRGB files are decoded when loaded.
    `opacity` is float32 (H, W) in [0, 1] with the same row order (its size may differ from
    the texture's): a surface point is kept where the filtered opacity(uv) >= alpha_cutoff
    and is a hole otherwise, for the camera and for the lights alike (alpha testing, as
    glTF's alphaMode MASK). None: the material is opaque everywhere.
    `emission` is the radiance [W/(m^2 sr), linear RGB] the surface emits from its front
    side (glTF's emissiveFactor, in these units): the renderer shows it and lights the scene
    with it as unshadowed point lights (lpv/lamps.py); Mitsuba gets an `area` emitter.
    """
    name: str = "material"
    albedo: tuple = (0.8, 0.8, 0.8)
    texture: np.ndarray | None = None
    opacity: np.ndarray | None = None
    alpha_cutoff: float = 0.5
    emission: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        a = np.asarray(self.albedo, dtype=np.float64).reshape(-1)
        if a.shape != (3,) or np.any(a < 0) or np.any(a > 1) or not np.all(np.isfinite(a)):
            raise ValueError(f"material {self.name!r}: albedo must be 3 numbers in [0, 1]")
        self.albedo = tuple(float(x) for x in a)
        if self.texture is not None:
            t = np.ascontiguousarray(self.texture, dtype=np.float32)
            if t.ndim != 3 or t.shape[2] != 3 or t.shape[0] < 1 or t.shape[1] < 1:
                raise ValueError(f"material {self.name!r}: texture must be (H, W, 3)")
            self.texture = t
        if self.opacity is not None:
            o = np.ascontiguousarray(self.opacity, dtype=np.float32)
            if o.ndim != 2 or o.shape[0] < 1 or o.shape[1] < 1:
                raise ValueError(f"material {self.name!r}: opacity must be (H, W)")
            if not np.all(np.isfinite(o)) or o.min() < 0 or o.max() > 1:
                raise ValueError(f"material {self.name!r}: opacity must lie in [0, 1]")
            self.opacity = o
        cutoff = float(self.alpha_cutoff)
        if not 0.0 <= cutoff <= 1.0:  # also rejects NaN
            raise ValueError(f"material {self.name!r}: alpha_cutoff must be in [0, 1]")
        self.alpha_cutoff = cutoff
        e = np.asarray(self.emission, dtype=np.float64).reshape(-1)
        if e.shape != (3,) or not np.all(np.isfinite(e)) or np.any(e < 0):
            raise ValueError(f"material {self.name!r}: emission must be 3 non-negative numbers")
        self.emission = tuple(float(x) for x in e)


@dataclass(eq=False)
class Mesh:
    """An indexed triangle mesh in world space.

    positions, normals: (V, 3) float32; uvs: (V, 2) float32; indices: (T, 3) uint32.
    Triangles [ranges[i][0], ranges[i][1]) use material ranges[i][2] (index into
    Scene.materials). Meshes are compared by identity, so the renderer can keep one GPU copy
    per Mesh object for as long as the object lives.
    """
    positions: np.ndarray
    normals: np.ndarray
    indices: np.ndarray
    uvs: np.ndarray | None = None
    ranges: list = field(default_factory=list)
    name: str = "mesh"

    def __post_init__(self):
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float32).reshape(-1, 3)
        self.normals = np.ascontiguousarray(self.normals, dtype=np.float32).reshape(-1, 3)
        self.indices = np.ascontiguousarray(self.indices, dtype=np.uint32).reshape(-1, 3)
        nv = len(self.positions)
        if self.uvs is None:
            self.uvs = np.zeros((nv, 2), np.float32)
        self.uvs = np.ascontiguousarray(self.uvs, dtype=np.float32).reshape(-1, 2)
        if len(self.normals) != nv or len(self.uvs) != nv:
            raise ValueError(f"mesh {self.name!r}: positions, normals and uvs differ in length")
        if not np.all(np.isfinite(self.positions)) or not np.all(np.isfinite(self.normals)):
            raise ValueError(f"mesh {self.name!r}: non-finite vertex data")
        if self.indices.size and int(self.indices.max()) >= nv:
            raise ValueError(f"mesh {self.name!r}: triangle index out of range")
        if not self.ranges:
            self.ranges = [(0, len(self.indices), 0)]
        self.ranges = [(int(a), int(b), int(m)) for a, b, m in self.ranges]

    @property
    def triangle_count(self) -> int:
        return len(self.indices)


@dataclass(eq=False)
class DirectionalLight:
    """Parallel light travelling along `direction`; `irradiance` in W/m^2 (RGB)."""
    direction: tuple = (0.0, -1.0, 0.0)
    irradiance: tuple = (1.0, 1.0, 1.0)

    def __post_init__(self):
        self.direction = _unit(self.direction, "light direction")
        self.irradiance = _vec3(self.irradiance, "irradiance")
        if np.any(self.irradiance < 0):
            raise ValueError("irradiance must be non-negative")


@dataclass(eq=False)
class SpotLight:
    """Point light emitting into a cone; `intensity` in W/sr (RGB) on the axis.

    Falloff as Mitsuba 3's `spot`: 1 for angles up to beam_width, then linear in the angle
    down to 0 at cutoff_angle (both in degrees, measured from the axis).
    """
    position: tuple = (0.0, 1.0, 0.0)
    direction: tuple = (0.0, -1.0, 0.0)
    intensity: tuple = (1.0, 1.0, 1.0)
    cutoff_angle: float = 20.0
    beam_width: float | None = None

    def __post_init__(self):
        self.position = _vec3(self.position, "light position")
        self.direction = _unit(self.direction, "light direction")
        self.intensity = _vec3(self.intensity, "intensity")
        if np.any(self.intensity < 0):
            raise ValueError("intensity must be non-negative")
        if self.beam_width is None:
            self.beam_width = 0.75 * self.cutoff_angle  # Mitsuba's default
        self.cutoff_angle = float(self.cutoff_angle)
        self.beam_width = float(self.beam_width)
        if not (0.0 < self.cutoff_angle < 90.0) or not (0.0 <= self.beam_width <= self.cutoff_angle):
            raise ValueError("spot light needs 0 < cutoff_angle < 90 and 0 <= beam_width <= cutoff_angle")

    def falloff(self, cos_theta):
        """Mitsuba's falloff_curve for the cosine of the angle to the axis (numpy)."""
        cos_theta = np.asarray(cos_theta, dtype=np.float64)
        cutoff, beam = np.radians(self.cutoff_angle), np.radians(self.beam_width)
        theta = np.arccos(np.clip(cos_theta, -1.0, 1.0))
        ramp = (cutoff - theta) / max(cutoff - beam, 1e-12)
        inner = np.where(cos_theta >= np.cos(beam), 1.0, ramp)
        return np.where(cos_theta > np.cos(cutoff), inner, 0.0)


@dataclass(eq=False)
class PointLight:
    """Isotropic point light; `intensity` in W/sr (RGB) in every direction, so its flux is
    4 pi intensity [W].

    `shadows`: True for a lamp that casts shadows and bounces light (an omnidirectional
    shadow map and RSM of its own); False for the many small lights (lamps, sparks) that
    are injected straight into the light volume and lit without shadows, as the slides'
    "massive lighting" does.
    """
    position: tuple = (0.0, 1.0, 0.0)
    intensity: tuple = (1.0, 1.0, 1.0)
    shadows: bool = True

    def __post_init__(self):
        self.position = _vec3(self.position, "light position")
        self.intensity = _vec3(self.intensity, "intensity")
        if np.any(self.intensity < 0):
            raise ValueError("intensity must be non-negative")
        self.shadows = bool(self.shadows)

    @property
    def flux(self) -> np.ndarray:
        """Total emitted flux [W, RGB]: intensity integrated over the sphere."""
        return 4 * np.pi * self.intensity


@dataclass(eq=False)
class Camera:
    """Perspective pinhole camera; `fov` is the vertical field of view in degrees."""
    position: tuple = (0.0, 0.0, 5.0)
    target: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 1.0, 0.0)
    fov: float = 45.0

    def __post_init__(self):
        self.position = _vec3(self.position, "camera position")
        self.target = _vec3(self.target, "camera target")
        self.up = _unit(self.up, "camera up")
        if np.allclose(self.position, self.target):
            raise ValueError("camera position and target coincide")
        if not (0.0 < float(self.fov) < 180.0):
            raise ValueError("camera fov must be in (0, 180) degrees")
        self.fov = float(self.fov)

    @property
    def forward(self) -> np.ndarray:
        f = self.target - self.position
        return f / np.linalg.norm(f)


@dataclass(eq=False)
class Scene:
    """Meshes, materials, lights and a default camera.

    `exposure` is the linear factor the tone mapper applies by default: a property of how
    bright the scene is, not of the renderer. `regions` maps names to axis-aligned boxes
    ((min xyz), (max xyz)) for per-region statistics; `cameras` names preset Cameras.
    """
    meshes: list
    materials: list
    lights: list
    camera: Camera
    name: str = "scene"
    exposure: float = 1.0
    regions: dict = field(default_factory=dict)
    # Named views (`lpv render SCENE --camera NAME`), so that views are reproducible.
    cameras: dict = field(default_factory=dict)

    def __post_init__(self):
        if not self.meshes or sum(m.triangle_count for m in self.meshes) == 0:
            raise ValueError(f"scene {self.name!r} has no triangles")
        if not self.materials:
            raise ValueError(f"scene {self.name!r} has no materials")
        for m in self.meshes:
            for _, _, mat in m.ranges:
                if not 0 <= mat < len(self.materials):
                    raise ValueError(f"mesh {m.name!r} refers to missing material {mat}")

    def surface_area(self) -> float:
        """Total area of all triangles [m^2]."""
        total = 0.0
        for m in self.meshes:
            p = m.positions.astype(np.float64)[m.indices]
            total += 0.5 * float(np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum())
        return total

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds of all geometry (float64 min, max)."""
        lo = np.min([m.positions.min(axis=0) for m in self.meshes if len(m.positions)], axis=0)
        hi = np.max([m.positions.max(axis=0) for m in self.meshes if len(m.positions)], axis=0)
        return lo.astype(np.float64), hi.astype(np.float64)
