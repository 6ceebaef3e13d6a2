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

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import transforms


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
    """Material: linear RGB albedo (base colour) times an optional base-colour texture, with
    an optional alpha mask, and glTF's metallic-roughness parameters.

    `roughness` and `metallic` in [0, 1] as glTF's roughnessFactor and metallicFactor: the
    GGX distribution's alpha is roughness^2; metallic 0 is a dielectric (a diffuse base
    under a specular coat with F0 = 0.04, Mitsuba's `roughplastic` of IOR 1.5), 1 a
    conductor whose F0 is the base colour, and values between blend the two BRDFs. The
    defaults, roughness 1 and metallic 0, are the purely diffuse (Lambertian) material, as
    before glossy materials existed: see `diffuse` and lpv/brdf.py.

    `texture` is linear RGB float32 (H, W, 3) with row 0 at v = 1 (the top of the image
    file), as glTF and OBJ store images; sRGB files are decoded when loaded.
    `opacity` is float32 (H, W) in [0, 1] with the same row order (its size may differ from
    the texture's): a surface point is kept where the filtered opacity(uv) >= alpha_cutoff
    and is a hole otherwise, for the camera and for the lights alike (alpha testing, as
    glTF's alphaMode MASK). None: the material is opaque everywhere.
    `emission` is the radiance [W/(m^2 sr), linear RGB] the surface emits from its front
    side (glTF's emissiveFactor, in these units): the renderer shows it and lights the scene
    with it as unshadowed point lights (lpv/lamp_set.py); Mitsuba gets an `area` emitter.
    """

    name: str = "material"
    albedo: tuple = (0.8, 0.8, 0.8)
    texture: np.ndarray | None = None
    opacity: np.ndarray | None = None
    alpha_cutoff: float = 0.5
    roughness: float = 1.0
    metallic: float = 0.0
    emission: tuple = (0.0, 0.0, 0.0)
    # glTF's metallicRoughness texture as (H, W, 2) [roughness, metallic] in [0, 1], times
    # the factors above; its normal texture as (H, W, 3) tangent-space unit normals (meshes
    # drawn with it need Mesh.tangents). Same row order as `texture`.
    metal_rough: np.ndarray | None = None
    normal_map: np.ndarray | None = None

    @property
    def diffuse(self) -> bool:
        """Whether this is the plain Lambertian material (roughness 1, metallic 0)."""
        return self.roughness == 1.0 and self.metallic == 0.0 and self.metal_rough is None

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
        for name in ("roughness", "metallic"):
            value = float(getattr(self, name))
            if not 0.0 <= value <= 1.0:  # also rejects NaN
                raise ValueError(f"material {self.name!r}: {name} must be in [0, 1]")
            setattr(self, name, value)
        self.metal_rough = _map(self.metal_rough, 2, self.name, "metal_rough", 0.0, 1.0)
        self.normal_map = _map(self.normal_map, 3, self.name, "normal_map", -1.0, 1.0)
        e = np.asarray(self.emission, dtype=np.float64).reshape(-1)
        if e.shape != (3,) or not np.all(np.isfinite(e)) or np.any(e < 0):
            raise ValueError(f"material {self.name!r}: emission must be 3 non-negative numbers")
        self.emission = tuple(float(x) for x in e)


def _map(a, channels: int, material: str, name: str, low: float, high: float):
    if a is None:
        return None
    a = np.ascontiguousarray(a, dtype=np.float32)
    if a.ndim != 3 or a.shape[2] != channels or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"material {material!r}: {name} must be (H, W, {channels})")
    if not np.all(np.isfinite(a)) or a.min() < low or a.max() > high:
        raise ValueError(f"material {material!r}: {name} must lie in [{low:g}, {high:g}]")
    return a


@dataclass(eq=False)
class Mesh:
    """An indexed triangle mesh in object space, placed in the world by `transform`.

    positions, normals: (V, 3) float32; uvs: (V, 2) float32; indices: (T, 3) uint32.
    Triangles [ranges[i][0], ranges[i][1]) use material ranges[i][2] (index into
    Scene.materials). `transform`: the 4x4 affine object -> world matrix (column vectors,
    identity by default); normals go through transforms.normal_matrix of its linear part.
    `tangents`: (V, 4) float32 unit tangents with the bitangent's sign in w (glTF's TANGENT),
    for normal-mapped materials (scene/tangents.py makes them from the UVs); None: none.
    Meshes are compared by identity, so the renderer can keep one GPU copy per Mesh object
    for as long as the object lives: the vertex data is fixed once made, and a moving
    object changes its `transform` (Scene.set_transform), which costs no upload.
    """

    positions: np.ndarray
    normals: np.ndarray
    indices: np.ndarray
    uvs: np.ndarray | None = None
    ranges: list = field(default_factory=list)
    name: str = "mesh"
    transform: np.ndarray | None = None
    tangents: np.ndarray | None = None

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
        if self.tangents is not None:
            self.tangents = np.ascontiguousarray(self.tangents, dtype=np.float32).reshape(-1, 4)
            if len(self.tangents) != nv or not np.all(np.isfinite(self.tangents)):
                raise ValueError(f"mesh {self.name!r}: tangents must be (V, 4) finite numbers")
        if not np.all(np.isfinite(self.positions)) or not np.all(np.isfinite(self.normals)):
            raise ValueError(f"mesh {self.name!r}: non-finite vertex data")
        if self.indices.size and int(self.indices.max()) >= nv:
            raise ValueError(f"mesh {self.name!r}: triangle index out of range")
        if not self.ranges:
            self.ranges = [(0, len(self.indices), 0)]
        self.ranges = [(int(a), int(b), int(m)) for a, b, m in self.ranges]
        self.transform = np.eye(4) if self.transform is None else self.transform
        # Object-space bounds, once: bounds() then costs 8 corners, not a pass over vertices.
        self._world_bounds = None
        self._local_bounds = (
            (
                self.positions.min(axis=0).astype(np.float64),
                self.positions.max(axis=0).astype(np.float64),
            )
            if nv
            else None
        )

    def __setattr__(self, key, value):
        if key == "transform" and value is not None:
            value = _affine(value, f"mesh {getattr(self, 'name', 'mesh')!r}: transform")
        super().__setattr__(key, value)

    @property
    def triangle_count(self) -> int:
        return len(self.indices)

    def bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """World-space axis-aligned bounds (float64 min, max) under the transform; None for
        a mesh without vertices."""
        if self._local_bounds is None:
            return None
        # Remembered for the transform it was computed for: the renderer asks several times
        # a frame (scene bounds, cascades' mesh sizes), and a still mesh's stays put.
        key = self.transform.tobytes()
        if self._world_bounds is None or self._world_bounds[0] != key:
            self._world_bounds = (
                key,
                transforms.transform_box(self.transform, *self._local_bounds),
            )
        return self._world_bounds[1]


def _affine(m, name: str) -> np.ndarray:
    a = np.array(m, dtype=np.float64)
    if a.shape != (4, 4) or not np.all(np.isfinite(a)) or not np.array_equal(a[3], [0, 0, 0, 1]):
        raise ValueError(f"{name} must be a finite 4x4 affine matrix (last row 0 0 0 1)")
    if np.linalg.det(a[:3, :3]) == 0.0:
        raise ValueError(f"{name} is singular: it would flatten the mesh")
    return a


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
        if not (0.0 < self.cutoff_angle < 90.0) or not (
            0.0 <= self.beam_width <= self.cutoff_angle
        ):
            raise ValueError(
                "spot light needs 0 < cutoff_angle < 90 and 0 <= beam_width <= cutoff_angle"
            )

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
        # np.allclose's test, without its cost (the viewer makes a camera every frame).
        gap = float(np.max(np.abs(self.position - self.target)))
        if gap <= 1e-8 + 1e-5 * float(np.max(np.abs(self.target))):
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
    bright the scene is, not of the renderer; None (scene files): metered from each frame
    (lpv/exposure.py). `regions` maps names to axis-aligned boxes
    ((min xyz), (max xyz)) for per-region statistics; `cameras` names preset Cameras.
    """

    meshes: list
    materials: list
    lights: list
    camera: Camera
    name: str = "scene"
    exposure: float | None = None
    regions: dict = field(default_factory=dict)
    # Named views (`lpv render SCENE --camera NAME`), so that views are reproducible.
    cameras: dict = field(default_factory=dict)
    # A function of the time t [s] to {mesh name: 4x4 transform} (`lpv render --animate`,
    # pose()); None for a still scene.
    animation: Callable[[float], dict] | None = None

    def __post_init__(self):
        if not self.meshes or sum(m.triangle_count for m in self.meshes) == 0:
            raise ValueError(f"scene {self.name!r} has no triangles")
        if not self.materials:
            raise ValueError(f"scene {self.name!r} has no materials")
        for m in self.meshes:
            for _, _, mat in m.ranges:
                if not 0 <= mat < len(self.materials):
                    raise ValueError(f"mesh {m.name!r} refers to missing material {mat}")

    def set_transform(self, name: str, matrix) -> None:
        """Place every mesh called `name` in the world by the 4x4 affine `matrix` (object ->
        world). Nothing is uploaded again: the next frame draws the same GPU copy moved."""
        meshes = [m for m in self.meshes if m.name == name]
        if not meshes:
            raise ValueError(
                f"scene {self.name!r} has no mesh {name!r} "
                f"(meshes: {', '.join(sorted({m.name for m in self.meshes}))})"
            )
        for m in meshes:
            m.transform = matrix

    def pose(self, t: float) -> None:
        """Set the transforms the scene's animation gives for time t [s]."""
        if self.animation is None:
            raise ValueError(f"scene {self.name!r} has no animation")
        for name, matrix in self.animation(float(t)).items():
            self.set_transform(name, matrix)

    def surface_area(self) -> float:
        """Total area of all triangles [m^2], as placed by their transforms."""
        total = 0.0
        for m in self.meshes:
            p = (m.positions.astype(np.float64) @ m.transform[:3, :3].T)[m.indices]
            total += 0.5 * float(
                np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
            )
        return total

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned world bounds of all geometry (float64 min, max), under the meshes'
        transforms (each mesh's object-space box transformed: it may exceed the tight box
        of the transformed vertices when a mesh is rotated)."""
        boxes = [b for b in (m.bounds() for m in self.meshes) if b is not None]
        return np.min([lo for lo, _ in boxes], axis=0), np.max([hi for _, hi in boxes], axis=0)
