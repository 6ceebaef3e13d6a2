"""Cell-to-cell propagation with 6 neighbours x 5 faces (lpv.sh for the geometry)."""

from __future__ import annotations

import math

import numpy as np

from .. import sh
from ..grid import Grid
from .geometry import crossing, face_blocking
from .lookup import sample


def _from_neighbour(
    volume: np.ndarray, m: np.ndarray, outside: np.ndarray | None = None
) -> np.ndarray:
    """out[d] = volume[d - m]: what each cell's neighbour on the -m side holds. Beyond the
    grid that is 0, or what `outside` (n+2)^3, the grid with a shell of one cell around
    it, holds in its shell (a parent cascade's inflow; its interior is ignored)."""
    n = volume.shape[0]
    padded = np.zeros((n + 2,) * 3 + volume.shape[3:]) if outside is None else outside.copy()
    padded[1:-1, 1:-1, 1:-1] = volume
    return padded[tuple(slice(1 - int(k), 1 - int(k) + n) for k in m)]


def _at_shared_faces(volume: np.ndarray, m: np.ndarray) -> np.ndarray:
    """A geometry-grid volume (n+1)^3 (x ...) interpolated at the face each cell shares with
    its neighbour on the -m side: c + 1/2 - m/2 in cell units; geometry cell k is on corner k."""
    n = volume.shape[0] - 1
    corners = Grid((-0.5, -0.5, -0.5), 1.0, n + 1)
    idx = np.stack(np.meshgrid(*(np.arange(n),) * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    faces = idx + 0.5 - 0.5 * m
    return sample(volume, corners, faces).reshape((n, n, n) + volume.shape[3:])


def face_quadrature(n: np.ndarray) -> np.ndarray:
    """sum over the 30 faces of dOmega_f max(0, n.w_f), over pi, for unit n (..., 3): what
    one step carries of a cosine lobe of flux pi along n read exactly (2.672 / pi = 0.851
    along an axis; the sphere's integral would be 1)."""
    q = np.zeros(np.shape(n)[:-1])
    for _, faces in sh.propagation_faces():
        for solid_angle, w in faces:
            q += solid_angle * np.maximum(0.0, n @ w)
    return q / math.pi


def as_lobes(volume: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Injected light read as what injection put there. Per cell and colour, 2-band SH
    with band-0 value a and band-1 value b.w at w is split into isotropic light and one
    clamped cosine lobe: a VPL of flux Phi along n is a = Phi / (4 pi), b = Phi / (2 pi) n,
    so |b| = 2a, and a sum of VPLs with different normals has |b| < 2a. Returns (isotropic
    intensity a - |b|/2, lobe peak, unit direction) with I(w) = iso + peak max(0, n.w):
    the lobe's peak 2|b| (its flux pi 2|b|) over face_quadrature(n), so that the 30
    faces carry the lobe's flux exactly. Read through the 2-band basis instead, a lobe is a
    third of its peak sideways and the step carries 1.138 of its flux."""
    a = np.maximum(volume[..., 0] * sh.Y00, 0.0)
    b = np.stack([volume[..., 1:] @ sh.basis(axis)[1:] for axis in np.eye(3)], axis=-1)
    length = np.linalg.norm(b, axis=-1)
    n = b / np.maximum(length, 1e-30)[..., None]
    length = np.minimum(length, 2.0 * a)
    peak = np.where(length > 0, 2.0 * length / np.maximum(face_quadrature(n), 1e-30), 0.0)
    return a - 0.5 * length, peak, n


def carried_share(volume: np.ndarray) -> np.ndarray:
    """(..., 3): per cell and colour, the share of what the 30 faces would read that a step
    sends on, flux / read, so that each step carries exactly the cell's flux.

    2-band SH with band-0 value a and band-1 value b.w at w has flux F = 4 pi a (the
    integral of a + b.w over the sphere). A step reads Q = sum_f dOmega_f max(0, I(w_f)).
    The 30 directions come in opposite pairs with equal solid angles, so without the clamp
    Q = sum_f dOmega_f (a + b.w_f) = 4 pi a = F exactly (isotropic light, and any light
    with a >= |b.w_f| everywhere); the clamp only adds, where light is directional enough
    for some face value to be negative: Q = 1.138 F for one VPL's lobe, and every step adds
    again. So F / Q <= 1, and 1 wherever the clamp does not act."""
    read = np.zeros(volume.shape[:-1])
    for _, faces in sh.propagation_faces():
        for solid_angle, w in faces:
            read += solid_angle * np.maximum(0.0, volume @ sh.basis(w))
    flux = 4.0 * math.pi * sh.Y00 * volume[..., 0]
    return np.where((flux > 0) & (read > 0), flux / np.maximum(read, 1e-300), 0.0)


def as_sent(volume: np.ndarray) -> np.ndarray:
    """The light a step sends on from each cell: its SH scaled by carried_share. The GPU's
    ping-pong volumes hold each iteration's light in this form (propagate.glsl)."""
    return volume * carried_share(volume)[..., None]


def _intensity(src: np.ndarray, lobes, w: np.ndarray) -> np.ndarray:
    """max(0, I(w)) of SH volumes (..., 3, 4), or, where `lobes` (as_lobes of the same
    cells) is given, their isotropic light plus lobe."""
    if lobes is None:
        return np.maximum(0.0, src @ sh.basis(w))
    iso, peak, n = lobes
    return iso + peak * np.maximum(0.0, n @ w)


def _reflected(volume: np.ndarray, axes: np.ndarray, albedo: np.ndarray, lobes=None) -> np.ndarray:
    """Light each cell sends towards each neighbour c + m that meets the geometry at their
    shared face face on (geometry.crossing, each face's light in its own direction), times
    the occluders' mean albedo,
    re-emitted in the cell as a cosine lobe back along -m (the occluder faces the light it
    blocks)."""
    out = np.zeros_like(volume)
    for m, faces in sh.propagation_faces():
        at_face, a = _at_shared_faces(axes, -m), _at_shared_faces(albedo, -m)
        blocked = np.zeros(volume.shape[:3] + (3,))
        for solid_angle, w in faces:
            b = crossing(at_face, w)[..., None]
            blocked += solid_angle * b * _intensity(volume, lobes, w)
        mean_albedo = np.where(a[..., 3:] > 0, a[..., :3] / np.maximum(a[..., 3:], 1e-30), 0.0)
        out += (mean_albedo * blocked)[..., None] * sh.cosine_lobe(-m) / math.pi
    return out


def propagate_step(
    volume: np.ndarray,
    axes: np.ndarray | None = None,
    outside: np.ndarray | None = None,
    injected: bool = False,
    keep: tuple | None = None,
    kernel: str = "beam",
) -> np.ndarray:
    """One iteration: every cell gathers from its 6 neighbours.

    Light leaving source s towards its neighbour d = s + m crosses the 5 faces of d other
    than the shared one. Through a face of solid angle dOmega (seen from s's centre) in
    direction w_f flows the flux Phi_f = dOmega * max(0, I_s(w_f)), and it goes on in the
    direction it travels: d adds a beam of flux Phi_f along w_f, whose SH coefficients are
    Phi_f Y(w_f) (the projection of Phi_f times a delta at w_f):
    coeffs += dOmega * max(0, I_s(w_f)) * Y(w_f). Each source is read as as_sent has it,
    so that the 30 faces carry its flux exactly.

    Why a beam: in free space a uniform radiance field stays as it is, and so does this
    step's. For a field a + b.w (no clamp) the step gives band 0 (1 / 4 pi) sum_f dOmega
    (a + b.w_f) = a and band 1 (3 / 4 pi) sum_f dOmega (b.w_f) w_f = b, since the 30 faces
    share the cube's symmetry: sum_f dOmega w_f w_f^T = (4 pi / 3) I. Re-emitted as a
    cosine lobe along w_f, whose band 1 is 2/3 of the beam's (sh.beam), a uniform field
    kept 2/3 of its direction a step; about the face normal, as the paper has it, 0.3686:
    light that crossed a side face 27 degrees off the main axis leaves it at 90 degrees,
    and the light diffuses with little drift (docs/propagation.md#the-kernel).
    The price of beams: near a small source light runs ahead along the grid's axes.

    With the occluders' axis shares (n+1)^3 x 3 (geometry.inject_geometry), each face's
    flux is multiplied by 1 - B(w_f), the blocking potential at the shared face in the
    face's direction, at least the occluders' coverage across that face
    (geometry.face_blocking); what the occluders reflect of it is reflected_step's.
    With `outside` (see _from_neighbour), light also enters from beyond the grid's faces.
    `injected`: the volume is the injected light, each cell read as its VPLs' lobes
    (as_lobes), which carry their flux already; light from `outside` is read as_sent.
    `keep` (first, last), inclusive cell indices (Grid.cells_around): only the cells
    within get light; those beyond stay dark (light that has left the scene's bounds).
    `kernel` "paper": each face's flux is re-emitted as a cosine lobe about the face's
    normal, Phi_f / pi lobe(normal) (m for the front face, the side axis s for a side face,
    w_f = SIDE_MAIN m + SIDE_SIDE s), the I3D paper's kernel, in place of the beam.
    """
    out = np.zeros_like(volume)
    lobes = as_lobes(volume) if injected else None
    sent = volume if injected else as_sent(volume)
    outside = None if outside is None else as_sent(outside)
    inside = np.ones(volume.shape[:3] + (1,))
    for m, faces in sh.propagation_faces():
        src = _from_neighbour(sent, m, outside)
        src_lobes = None if lobes is None else tuple(_from_neighbour(x, m) for x in lobes)
        from_inside = _from_neighbour(inside, m)  # 0 where the neighbour is beyond the grid
        at_face = None if axes is None else _at_shared_faces(axes, m)
        for solid_angle, w in faces:
            transmitted = (
                1.0
                if axes is None
                else (1.0 - face_blocking(at_face, w, int(np.argmax(np.abs(m)))))[..., None]
            )
            intensity = _intensity(src, None, w)  # (n, n, n, 3)
            if src_lobes is not None:
                intensity = np.where(from_inside > 0, _intensity(src, src_lobes, w), intensity)
            flux = solid_angle * transmitted * intensity  # through the face [W]
            if kernel == "paper":
                normal = m if np.array_equal(w, m) else (w - sh.SIDE_MAIN * m) / sh.SIDE_SIDE
                out += flux[..., None] * sh.cosine_lobe(normal) / math.pi
            else:
                out += flux[..., None] * sh.beam(w)
    if keep is not None:
        kept = np.zeros(volume.shape[:3], bool)
        kept[tuple(slice(a, b + 1) for a, b in zip(*keep))] = True
        out[~kept] = 0.0
    return out


def reflected_step(
    volume: np.ndarray, axes: np.ndarray, albedo: np.ndarray, injected: bool = False
) -> np.ndarray:
    """What the occluders reflect of the light propagate_step(volume, axes, injected=...)
    sends (the next bounce's light, as cosine lobes: _reflected), each cell read as that
    step reads it."""
    sent = volume if injected else as_sent(volume)
    return _reflected(sent, axes, albedo, as_lobes(volume) if injected else None)


def propagate(
    volume: np.ndarray,
    iterations: int,
    axes: np.ndarray | None = None,
    albedo: np.ndarray | None = None,
    inflow: np.ndarray | None = None,
    bounces: int = 1,
    keep: tuple | None = None,
    kernel: str = "beam",
) -> tuple[np.ndarray, np.ndarray]:
    """(the injected volume plus the propagated light, the propagated light alone).

    The propagated light after k iterations, z_k, holds the light of every path of 1 to k
    steps: z_1 = s, the first step's light (propagate_step of the injected volume, read as
    its VPLs' lobes, with `inflow` (n+2)^3, lpv.reference.cascades.inflow_shell, the light
    that enters through the grid's faces from a parent cascade), and
        z_(k+1) = s + propagate_step(z_k).
    Without the clamp of max(0, I) in each face's flux this is the sum of the first k
    steps of a wavefront that starts as s, each from the previous one (s, P s, P^2 s, ...),
    and each cell has seen the wavefront pass once. Summed first, the clamp acts on all of
    a cell's light at once, which is where the 2-band basis reads its directions best:
    a wavefront's light beside a lit floor, some steps on, travels nearly level, which 2
    bands read as nearly isotropic, so that the clamp sent a part of it down onto the floor,
    which lit itself (a lit plane in free space got 0.080 of its direct light from itself,
    0.000 now: docs/propagation.md#the-sum-of-the-light-so-far); the light that went up from
    the floor before cancels it in the sum. The light also reaches farther: above a lit
    12 x 12-cell patch, 8 cells up, 0.56 of the exact irradiance as wavefronts, 0.76 so.
    `keep`: the cells that hold light (propagate_step).

    `bounces` B > 1 (with `axes` and the albedo volume `albedo`): what the occluders
    reflect of the light a bounce propagates, reflected_step of its injected light and of
    its propagated light before the last iteration, is the next bounce's injected light: it
    goes into the sum, as the VPLs' light does, and propagates `iterations` times of its
    own (without inflow: the parent's light entered with the first bounce). Bounce B
    reflects nothing, so exactly B bounces are in, and each bounce carries at most the
    occluders' largest albedo times the previous one's flux (what the occluders block is
    stopped, so no light is blocked twice). The propagated light returned is bounce B's.
    `kernel`: propagate_step's."""
    if bounces > 1 and (axes is None or albedo is None):
        raise ValueError("bounces > 1 need the occluders' axes and albedo")
    accumulated = volume.copy()
    seed = volume
    z = np.zeros_like(volume)
    for bounce in range(bounces):
        reflect = bounce < bounces - 1
        z = np.zeros_like(volume)
        reflected = np.zeros_like(volume)
        if iterations > 0:
            if reflect:
                reflected += reflected_step(seed, axes, albedo, injected=True)
            first = propagate_step(
                seed, axes, inflow if bounce == 0 else None, injected=True, keep=keep, kernel=kernel
            )
            z = first
            for k in range(1, iterations):
                if reflect and k == iterations - 1:
                    reflected += reflected_step(z, axes, albedo)
                z = first + propagate_step(z, axes, keep=keep, kernel=kernel)
        accumulated += z + reflected
        seed = reflected
    return accumulated, z
