"""Ground truth from Mitsuba 3: export a Scene to it and render reference AOVs.

    from lpv.compare.mitsuba import reference_aovs, reference_halves
    ref = reference_aovs(scene, scene.camera, 256, 256, spp=256)
    ref["indirect"]  # (256, 256, 3) float32, the same quantity as our frame.aovs["indirect"]
    pair = reference_halves(scene, scene.camera, 256, 256, spp=1024)
    pair.mean["color"], pair.a["color"], pair.b["color"]  # two independent 512 spp halves

The export is exact for what the scene model holds: the same world-space triangles (each
mesh's vertices through its transform) with their vertex normals and UVs, two-sided
materials (diffuse; glossy ones as `roughplastic`, `roughconductor` or a `blendbsdf` of
both, see glossy_bsdf; alpha-masked ones inside a `mask`; emissive ones with an `area`
emitter), Mitsuba's own `directional`, `spot` and `point` emitters (whose units and falloff
the model copies) and a pinhole camera with our vertical field of view and our view frame.
References are cached on disk, keyed by a hash of everything that determines them.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import brdf, transforms
from ..errors import InputError
from ..reference.placement import world_vertices
from ..scene.model import Camera, DirectionalLight, Material, Mesh, PointLight, Scene, SpotLight
from ..tooling.progress import Progress

PREFERRED_VARIANT = "llvm_ad_rgb"
FALLBACK_VARIANT = "scalar_rgb"
REFERENCE_AOVS = ("color", "direct", "indirect", "albedo", "normal")
# Each reference is the average of this many renders with different seeds, so that a long
# render can show its progress.
CHUNKS = 4
# Albedo, shading normal and hit position: what the G-buffer checks need.
_AOV_LIST = "albedo:albedo,nn:sh_normal,pp:position"

# Dr.Jit's LLVM backend aborts the process (an LLVM "Cannot select" error, no exception)
# when it compiles with Debian 12's LLVM 15; LLVM 19 (Debian's `libllvm19`) works.
_LIBRARY_DIRS = (
    "/usr/lib/x86_64-linux-gnu",
    "/usr/lib/aarch64-linux-gnu",
    "/usr/lib/llvm-19/lib",
    "/usr/lib64",
    "/usr/lib",
    "/usr/local/lib",
)
_LLVM19_NAMES = ("libLLVM-19.so*", "libLLVM.so.19*")
_PROBE_TIMEOUT_S = 300
# A tiny render that goes through the kernels a reference needs: mesh, diffuse BSDF,
# emitter sampling, the path tracer and the film.
_PROBE = """
import mitsuba as mi
mi.set_variant({variant!r})
scene = mi.load_dict({{
    "type": "scene",
    "integrator": {{"type": "path", "max_depth": 3}},
    "floor": {{"type": "rectangle", "bsdf": {{"type": "twosided", "bsdf": {{"type": "diffuse"}}}}}},
    "sun": {{"type": "directional", "direction": [0.3, 0.2, -1.0]}},
    "sensor": {{"type": "perspective",
               "to_world": mi.ScalarTransform4f().look_at([0, 0, 3], [0, 0, 0], [0, 1, 0]),
               "film": {{"type": "hdrfilm", "width": 8, "height": 8}}}},
}})
mi.render(scene, spp=4)
"""

_chosen_variant: str | None = None


def _mitsuba():
    try:
        import mitsuba
    except ImportError:
        raise InputError("Mitsuba 3 is not installed: pip install mitsuba") from None
    return mitsuba


def _find_libllvm19() -> str | None:
    for folder in _LIBRARY_DIRS:
        for pattern in _LLVM19_NAMES:
            hits = sorted(Path(folder).glob(pattern))
            if hits:
                return str(hits[0])
    return None


def variant_works(variant: str) -> bool:
    """Whether `variant` renders, tried in a subprocess because its failure may be an abort."""
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE.format(variant=variant)],
            capture_output=True,
            timeout=_PROBE_TIMEOUT_S,
        )
    except subprocess.TimeoutExpired:
        return False
    return done.returncode == 0


def choose_variant() -> str:
    """llvm_ad_rgb where it works on this machine, else scalar_rgb; decided once per process.

    Points Dr.Jit at a libLLVM 19 found in the usual library folders unless
    DRJIT_LIBLLVM_PATH is already set (then that one is used).
    """
    global _chosen_variant
    if _chosen_variant is None:
        # Dr.Jit loads libLLVM when it is imported: once it is, this process keeps its
        # LLVM, and the probe must see the same setting to speak for it.
        if "DRJIT_LIBLLVM_PATH" not in os.environ and "drjit" not in sys.modules:
            found = _find_libllvm19()
            if found:
                os.environ["DRJIT_LIBLLVM_PATH"] = found
        _mitsuba()
        if variant_works(PREFERRED_VARIANT):
            _chosen_variant = PREFERRED_VARIANT
        else:
            print(
                f"lpv: Mitsuba's {PREFERRED_VARIANT} does not run here (on Debian 12 install "
                f"libllvm19); using the slower {FALLBACK_VARIANT}",
                file=sys.stderr,
            )
            _chosen_variant = FALLBACK_VARIANT
    return _chosen_variant


def mitsuba_with_variant():
    """The mitsuba module with choose_variant()'s variant set."""
    variant = choose_variant()  # first: it may set up the environment that Dr.Jit reads
    mi = _mitsuba()
    if mi.variant() != variant:
        mi.set_variant(variant)
    return mi


# ---------------------------------------------------------------------------- export


def _to_world(mi, eye, target, up):
    """Mitsuba's frame for a camera or spot at `eye` looking at `target`: local +z forward,
    +y up, +x to the left. Built from our own view matrix so that the exported camera has
    exactly our frame, also where `up` is parallel to the view direction."""
    view_to_world = np.linalg.inv(transforms.look_at(eye, target, up))
    # Our view looks down -z with +x to the right: half a turn about y gives Mitsuba's.
    return mi.ScalarTransform4f(view_to_world @ np.diag([-1.0, 1.0, -1.0, 1.0]))


def _rgb(value) -> dict:
    return {"type": "rgb", "value": [float(x) for x in value]}


def _bsdf(mi, material: Material):
    if material.texture is None:
        reflectance = _rgb(material.albedo)
    else:
        # Scaling the texels by the albedo factor commutes with bilinear filtering, so this is
        # albedo * texture(uv). raw: the texels are linear already, no sRGB decoding.
        texels = material.texture * np.asarray(material.albedo, np.float32)
        reflectance = {
            "type": "bitmap",
            "bitmap": mi.Bitmap(texels),
            "raw": True,
            "filter_type": "bilinear",
            "wrap_mode": "repeat",
        }
    inner = (
        {"type": "diffuse", "reflectance": reflectance}
        if material.diffuse
        else glossy_bsdf(material, reflectance)
    )
    bsdf = {"type": "twosided", "bsdf": inner}
    if material.opacity is not None:
        bsdf = {"type": "mask", "opacity": _mask_opacity(mi, material), "bsdf": bsdf}
    return mi.load_dict(bsdf)


def glossy_bsdf(material: Material, reflectance: dict | None = None) -> dict:
    """Our microfacet BRDF (lpv/brdf.py) in Mitsuba's terms, GGX with alpha = roughness^2
    (at least brdf.ALPHA_MIN) and Smith's separable masking in both:
    metallic 0: `roughplastic`, int_ior 1.5 and ext_ior 1 (F0 0.04), the base colour as its
    diffuse_reflectance (linear: nonlinear false, its default);
    metallic 1: `roughconductor` with, per channel, the complex index (eta, k) whose exact
    Fresnel has F0 = the base colour at normal incidence and follows our Schlick curve
    closest (brdf.conductor_ior);
    between: `blendbsdf` of the two, weight = metallic (glTF's linear mix).
    A base-colour texture of a conductor is not exported (only its factor): Mitsuba's
    conductor takes eta and k as textures, which would need per-texel inversion."""
    if reflectance is None:  # the base colour factor alone
        reflectance = _rgb(material.albedo)
    a = float(brdf.alpha(material.roughness))
    plastic = {
        "type": "roughplastic",
        "distribution": "ggx",
        "alpha": a,
        "int_ior": brdf.IOR,
        "ext_ior": 1.0,
        "diffuse_reflectance": reflectance,
    }
    eta, k = brdf.conductor_ior(material.albedo)
    conductor = {
        "type": "roughconductor",
        "distribution": "ggx",
        "alpha": a,
        "eta": _rgb(eta),
        "k": _rgb(k),
    }
    if material.metallic == 0.0:
        return plastic
    if material.metallic == 1.0:
        return conductor
    return {"type": "blendbsdf", "weight": material.metallic, "a": plastic, "b": conductor}


def _mask_opacity(mi, material: Material) -> dict:
    """Our alpha test as Mitsuba's `mask` BSDF, which is stochastic transparency (a ray
    passes with probability 1 - opacity) and has no cutoff: given the opacity map already
    thresholded, 0 or 1 per texel, it is an alpha test too. Looked up `nearest`, its
    boundaries lie on texel edges. Ours, the cutoff applied to the bilinearly filtered map,
    lie there too for a 0/1 map and the cutoff 0.5 (such a map crosses 0.5 halfway between
    texel centres); otherwise they may lie up to half a texel from Mitsuba's. Mitsuba does
    not mipmap: far away, where our mipmaps average the map, holes smaller than a pixel
    close differently."""
    keep = (material.opacity >= material.alpha_cutoff).astype(np.float32)
    return {
        "type": "bitmap",
        "bitmap": mi.Bitmap(keep[..., None]),
        "raw": True,
        "filter_type": "nearest",
        "wrap_mode": "repeat",
    }


def _mesh(mi, mesh: Mesh, world: tuple, start: int, stop: int, material: Material, name: str):
    """Triangles [start, stop) of `mesh` as a Mitsuba mesh with only the vertices they use,
    in world space: `world` is the mesh's (positions, normals) through its transform
    (world_vertices, what a `to_world` would do on loading a file), as our vertex stage
    moves them."""
    used, faces = np.unique(mesh.indices[start:stop].ravel(), return_inverse=True)
    uvs = mesh.uvs[used].copy()
    # Our v (OpenGL, trimesh) is 0 at the bottom of the image; Mitsuba's is 0 at the top,
    # row 0 of the bitmap (its OBJ loader flips v the same way).
    uvs[:, 1] = 1.0 - uvs[:, 1]
    props = mi.Properties()
    props["bsdf"] = _bsdf(mi, material)
    if any(material.emission):
        # Radiance [W/(m^2 sr)] from the front side (the normals' side), as ours.
        props["emitter"] = mi.load_dict({"type": "area", "radiance": _rgb(material.emission)})
    shape = mi.Mesh(
        name,
        vertex_count=len(used),
        face_count=stop - start,
        props=props,
        has_vertex_normals=True,
        has_vertex_texcoords=True,
    )
    params = mi.traverse(shape)
    positions, normals = world
    params["vertex_positions"] = positions[used].astype(np.float32).ravel()
    params["vertex_normals"] = normals[used].astype(np.float32).ravel()
    params["vertex_texcoords"] = uvs.ravel()
    params["faces"] = faces.astype(np.uint32)
    params.update()
    return shape


def _emitter(mi, light) -> dict:
    if isinstance(light, DirectionalLight):
        return {
            "type": "directional",
            "direction": [float(x) for x in light.direction],
            "irradiance": _rgb(light.irradiance),
        }  # W/m^2
    if isinstance(light, SpotLight):
        # The cone is round, so any up will do (look_at copes with one along the axis).
        return {
            "type": "spot",
            "to_world": _to_world(
                mi, light.position, light.position + light.direction, (0.0, 1.0, 0.0)
            ),
            "intensity": _rgb(light.intensity),  # W/sr on the axis
            "cutoff_angle": light.cutoff_angle,
            "beam_width": light.beam_width,
        }  # degrees
    if isinstance(light, PointLight):
        return {
            "type": "point",
            "position": [float(x) for x in light.position],
            "intensity": _rgb(light.intensity),
        }  # W/sr
    raise TypeError(f"no Mitsuba emitter for {type(light).__name__}")


def _has_masks(scene: Scene) -> bool:
    return any(m.opacity is not None for m in scene.materials)


def _integrator(kind: str, max_depth: int, masks: bool = False) -> dict:
    if kind == "path":
        # Mitsuba's `path` counts a ray's pass through a mask's hole as a bounce (max_depth 2
        # would then see nothing through it) and its shadow rays stop at a mask, holes and
        # all; `volpath` continues through null surfaces without counting them and takes
        # their transmission into its shadow rays. Used only where it matters, so that
        # references of scenes without masks stay as they were.
        return {"type": "volpath" if masks else "path", "max_depth": int(max_depth)}
    if kind == "aov":
        return {"type": "aov", "aovs": _AOV_LIST}
    raise ValueError(f"integrator must be 'path' or 'aov', got {kind!r}")


def to_mitsuba(
    scene: Scene,
    camera: Camera,
    width: int,
    height: int,
    spp: int,
    max_depth: int,
    seed: int = 0,
    integrator: str = "path",
) -> dict:
    """`scene` seen from `camera` as a dict for `mi.load_dict`, in the chosen variant.

    One Mitsuba mesh per material range of each Mesh. `integrator`: "path" (max_depth 2 is
    direct light only, 3 adds one bounce; Mitsuba's `volpath` where the scene has alpha
    masks) or "aov" (albedo, sh_normal, position; max_depth is then unused). Mitsuba's aov
    integrator reports the first surface a ray meets, holes of masks included: its albedo
    and normal show a masked surface where ours show what lies behind its holes.
    """
    mi = mitsuba_with_variant()
    sensor = {
        "type": "perspective",
        "fov": camera.fov,
        "fov_axis": "y",  # our fov is vertical
        "to_world": _to_world(mi, camera.position, camera.target, camera.up),
        "film": {
            "type": "hdrfilm",
            "width": int(width),
            "height": int(height),
            "rfilter": {"type": "box"},
            "pixel_format": "rgb",
        },
        "sampler": {"type": "independent", "sample_count": int(spp), "seed": int(seed)},
    }
    out = {
        "type": "scene",
        "integrator": _integrator(integrator, max_depth, _has_masks(scene)),
        "sensor": sensor,
    }
    for i, mesh in enumerate(scene.meshes):
        world = world_vertices(mesh)  # once per mesh, not per material range
        for j, (start, stop, mat) in enumerate(mesh.ranges):
            if stop > start:
                out[f"mesh{i}_{j}"] = _mesh(
                    mi,
                    mesh,
                    world,
                    start,
                    stop,
                    scene.materials[mat],
                    f"{mesh.name}:{scene.materials[mat].name}",
                )
    for k, light in enumerate(scene.lights):
        out[f"light{k}"] = _emitter(mi, light)
    return out


# ---------------------------------------------------------------------------- rendering


def _chunk_spp(spp: int) -> list[int]:
    n = min(CHUNKS, spp)
    base, extra = divmod(spp, n)
    return [base + (i < extra) for i in range(n)]


def _render(
    scene: Scene,
    camera: Camera,
    width: int,
    height: int,
    spp: int,
    bounces: int,
    seed: int,
    progress: bool,
) -> dict:
    mi = mitsuba_with_variant()
    mi_scene = mi.load_dict(to_mitsuba(scene, camera, width, height, spp, 2 + bounces, seed))
    masks = _has_masks(scene)
    integrators = {
        "aov": mi.load_dict(_integrator("aov", 0)),
        "direct": mi.load_dict(_integrator("path", 2, masks)),
        "color": mi.load_dict(_integrator("path", 2 + bounces, masks)),
    }
    chunks = _chunk_spp(spp)
    bar = Progress(len(chunks) * len(integrators), progress, f"mitsuba {width}x{height} {spp} spp")
    sums = {}
    for c, n in enumerate(chunks):
        # The same seed for `direct` and `color` within a chunk: their first two path
        # vertices then coincide, so color - direct has little noise of its own.
        chunk_seed = seed * CHUNKS + c
        for name, integrator in integrators.items():
            image = np.asarray(
                mi.render(mi_scene, integrator=integrator, spp=n, seed=chunk_seed), dtype=np.float64
            )
            sums[name] = sums.get(name, 0.0) + n * image
            bar.step()
    bar.close()
    mean = {name: total / spp for name, total in sums.items()}
    # The aov integrator's channels, in the order of _AOV_LIST, are the last nine.
    albedo, normal, position = np.split(mean["aov"][..., -9:], 3, axis=-1)
    # Mitsuba's shading normal keeps the mesh's side; ours faces the camera (two-sided).
    towards_camera = np.asarray(camera.position) - position
    normal = np.where(np.sum(normal * towards_camera, axis=-1, keepdims=True) < 0, -normal, normal)
    out = {
        "color": mean["color"],
        "direct": mean["direct"],
        "indirect": mean["color"] - mean["direct"],
        "albedo": albedo,
        "normal": normal,
    }
    return {name: np.ascontiguousarray(out[name], dtype=np.float32) for name in REFERENCE_AOVS}


# ---------------------------------------------------------------------------- cache


def _feed(h, value):
    """Hash `value` unambiguously: arrays with dtype and shape, sequences element-wise."""
    if isinstance(value, np.ndarray):
        h.update(f"array{value.dtype.str}{value.shape}".encode())
        h.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, (list, tuple)):
        h.update(b"(")
        for item in value:
            _feed(h, item)
        h.update(b")")
    else:
        h.update(repr(value).encode())
    h.update(b";")


def _cache_key(scene: Scene, camera: Camera, settings: tuple) -> str:
    h = hashlib.sha256()
    # A transform counts where it moves a mesh, so that still scenes keep the keys they had;
    # roughness/metallic and emission only where a material has them.
    _feed(
        h,
        [
            (m.positions, m.normals, m.uvs, m.indices, m.ranges)
            + ((m.transform,) if not np.array_equal(m.transform, np.eye(4)) else ())
            for m in scene.meshes
        ],
    )
    _feed(
        h,
        [
            (m.albedo, m.texture, m.opacity, m.alpha_cutoff)
            + (() if m.diffuse else (m.roughness, m.metallic))
            + ((m.emission,) if any(m.emission) else ())
            for m in scene.materials
        ],
    )
    _feed(h, [(type(light).__name__, sorted(vars(light).items())) for light in scene.lights])
    _feed(h, (camera.position, camera.target, camera.up, camera.fov))
    _feed(h, settings)
    return h.hexdigest()


def _cache_dir(key: str) -> Path:
    root = os.environ.get("LPV_CACHE")
    return (Path(root) if root else Path.cwd() / ".lpv-cache") / "reference" / key


def _load(folder: Path) -> dict | None:
    files = {name: folder / f"{name}.npy" for name in REFERENCE_AOVS}
    if not all(f.is_file() for f in files.values()):
        return None
    return {name: np.load(f) for name, f in files.items()}


def _store(folder: Path, aovs: dict):
    # Written beside the target and renamed into place, so that a reader never sees half
    # an entry; if another process stored the same entry first, its copy is kept.
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}-", dir=folder.parent))
    for name, array in aovs.items():
        np.save(staging / f"{name}.npy", array)
    try:
        staging.rename(folder)
    except OSError:
        shutil.rmtree(staging, ignore_errors=True)


def reference_aovs(
    scene: Scene,
    camera: Camera,
    width: int,
    height: int,
    spp: int,
    bounces: int = 1,
    seed: int = 0,
    progress: bool = True,
) -> dict:
    """Mitsuba's AOVs of `scene` from `camera`: float32 (H, W, 3), row 0 at the top.

    color: path tracing with `bounces` indirect bounces (max_depth 2 + bounces); direct:
    max_depth 2; indirect: color - direct (the same seeds, so non-negative up to noise);
    albedo; normal: the shading normal turned to face the camera, as ours. Averages over
    pixels (Mitsuba antialiases), so edge pixels blend their surfaces. Cached on disk under
    $LPV_CACHE (default ./.lpv-cache)/reference/<key>/.
    """
    if spp < 1 or bounces < 0 or width < 1 or height < 1:
        raise InputError(
            f"reference needs spp >= 1, bounces >= 0 and a non-empty image, got "
            f"{width}x{height}, spp {spp}, bounces {bounces}"
        )
    variant = choose_variant()
    settings = (
        int(width),
        int(height),
        int(spp),
        int(bounces),
        int(seed),
        CHUNKS,
        _mitsuba().__version__,
        variant,
    )
    folder = _cache_dir(_cache_key(scene, camera, settings))
    cached = _load(folder)
    if cached is not None:
        return cached
    aovs = _render(
        scene, camera, int(width), int(height), int(spp), int(bounces), int(seed), progress
    )
    _store(folder, aovs)
    return aovs


@dataclass(frozen=True)
class ReferencePair:
    """A reference rendered as two independent halves (different seeds, spp/2 each): `mean`
    is their average, the reference of record; a and b measure its noise
    (metrics.nrmse_corrected, metrics.noise_floor)."""

    a: dict
    b: dict
    spp: int  # both halves together
    mean: dict = field(init=False)

    def __post_init__(self):
        object.__setattr__(
            self,
            "mean",
            {name: (self.a[name] + self.b[name]) * np.float32(0.5) for name in REFERENCE_AOVS},
        )


def reference_halves(
    scene: Scene,
    camera: Camera,
    width: int,
    height: int,
    spp: int,
    bounces: int = 1,
    seed: int = 0,
    progress: bool = True,
) -> ReferencePair:
    """reference_aovs as two independent halves of spp/2 samples each (spp even, >= 2).

    Half a is reference_aovs(..., spp / 2, seed=2 seed), half b the same with seed
    2 seed + 1: each is cached as any reference (the key names its own seed and spp), and
    their renders' seeds (seed * CHUNKS + chunk) never coincide."""
    if spp < 2 or spp % 2:
        raise InputError(f"a reference in two independent halves needs an even spp >= 2, got {spp}")
    a, b = (
        reference_aovs(
            scene,
            camera,
            width,
            height,
            spp // 2,
            bounces=bounces,
            seed=2 * seed + half,
            progress=progress,
        )
        for half in (0, 1)
    )
    return ReferencePair(a, b, spp)
