"""Per-light view of the scene: the projection its shadow map and RSM are rendered with,
and the uniforms the shaders need to evaluate it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import shadow_cascades, transforms
from ..scene.model import DirectionalLight, PointLight, SpotLight

DIRECTIONAL, SPOT, POINT = 0, 1, 2
# A shadowed point light is seen through the six 90-degree faces of a cube around it, in
# this order (face i looks along CUBE_AXES[i]); lights.glsl's cube_face() numbers them alike.
CUBE_AXES = np.array(
    [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)], np.float64
)
FACES = len(CUBE_AXES)


@dataclass
class LightView:
    kind: int
    view_proj: np.ndarray
    uniforms: dict
    max_flux: float  # upper bound on the flux [W, per channel] the RSM can capture


def light_views(
    light, lo: np.ndarray, hi: np.ndarray, focus=None, texels: int | None = None
) -> list[LightView]:
    """The views a light's shadow maps and RSMs are rendered from: one for a directional or
    spot light (light_view), the six cube faces of a point light that casts shadows
    (point_faces), none for a point light without shadows (lit and injected without maps).

    Remembered by value (the light's fields, the box, the focus): a still light is seen the
    same way every frame, and building its views costs about 50 us of numpy a view, a
    sizeable part of a frame's Python time with cascades. Treat the views as read-only."""
    key = (
        type(light),
        tuple((k, np.asarray(v).tobytes()) for k, v in sorted(vars(light).items())),
        np.asarray(lo, np.float64).tobytes(),
        np.asarray(hi, np.float64).tobytes(),
        None if focus is None else (np.asarray(focus[0], np.float64).tobytes(), float(focus[1])),
        texels,
    )
    views = _REMEMBERED.get(key)
    if views is None:
        if len(_REMEMBERED) >= 256:  # lights that move: forget the old frames' views
            _REMEMBERED.clear()
        if isinstance(light, PointLight):
            views = point_faces(light, lo, hi) if light.shadows else []
        else:
            views = [light_view(light, lo, hi, focus, texels)]
        _REMEMBERED[key] = views
    return views


_REMEMBERED: dict = {}


def view_groups(views: list[LightView]) -> list[list[LightView]]:
    """The views light by light, in order: a shadowed point light's six cube faces together
    (face order, as point_faces makes them), a sun's shadow cascades together (nearest
    first, as cascade_views makes them), every other view alone."""
    groups, i = [], 0
    while i < len(views):
        size = FACES if views[i].kind == POINT else views[i].uniforms.get("light_cascades", 1)
        group = views[i : i + size]
        key = "light_face" if views[i].kind == POINT else "light_cascade"
        assert size == 1 or [v.uniforms[key] for v in group] == list(range(size))
        groups.append(group)
        i += size
    return groups


def follows_focus(light) -> bool:
    """Whether the light's RSM view changes with a cascade's focus: only the sun's (an
    orthographic view that can cover a part of the scene); cones and cubes see it whole."""
    return isinstance(light, DirectionalLight)


def point_faces(light: PointLight, lo: np.ndarray, hi: np.ndarray) -> list[LightView]:
    """Six perspective views of 90 degrees (a cube map's faces, as six 2D maps) from the
    light's position out to the far corner of the scene box [lo, hi]; together they see
    every direction once. Each face is a spot of half-angle 45 degrees without falloff
    (light_tan_half = 1), so the RSM's texel solid angle and the shadow lookup are the
    spot's; the direct pass takes the six in a row (light_face 0 .. 5) and looks each point
    up in the face whose pyramid holds it. The view does not depend on a cascade's focus."""
    p = light.position
    far = float(np.max(np.linalg.norm(transforms.box_corners(lo, hi) - p, axis=1))) * 1.01
    near = max(far * 1e-3, 1e-4)
    proj = transforms.perspective(90.0, 1.0, near, far)
    # A face subtends 4 pi / 6 sr, so the flux into it is at most I_max 4 pi / 6 [W]; the
    # six faces' bounds add up to the light's 4 pi I_max. (The RSM's midpoint texel solid
    # angles overshoot 4 pi / 6 by 0.1% at 16^2 texels, 4e-6 at 256^2: within the 2x
    # headroom fixed_point_scale leaves.)
    max_flux = float(np.max(light.intensity)) * 4 * math.pi / 6
    views = []
    for face, axis in enumerate(CUBE_AXES):
        uniforms = dict(
            light_kind=POINT,
            light_dir=axis,
            light_pos=p,
            light_power=light.intensity,
            light_tan_half=1.0,
            light_face=face,
        )
        views.append(
            LightView(POINT, proj @ transforms.look_at(p, p + axis, (0, 1, 0)), uniforms, max_flux)
        )
    return views


def light_view(
    light, lo: np.ndarray, hi: np.ndarray, focus=None, texels: int | None = None
) -> LightView:
    """The light's view of the scene box [lo, hi]. A directional light's orthographic view
    covers the whole box, or with `focus` = (centre, radius) only the sphere around it (a
    cascade's RSM), still taking in every occluder between it and the light; with `texels`
    (the map's side) that view is snapped to whole texels across the light's direction, so
    that a moving focus does not make the texels' VPLs crawl over surfaces. A spot light's
    view is its cone whatever the focus."""
    centre = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-6)
    if isinstance(light, DirectionalLight):
        half = radius
        if focus is not None:
            centre, half = np.asarray(focus[0], np.float64), min(float(focus[1]), radius)
        if texels:
            basis = shadow_cascades.light_basis(light.direction)
            texel = 2 * half / texels
            across = basis @ centre
            centre = centre + basis.T @ (np.round(across / texel) * texel - across)
        return _sun_view(light, lo, hi, centre, half)
    if isinstance(light, SpotLight):
        p, d = light.position, light.direction
        far = float(np.max(np.linalg.norm(transforms.box_corners(lo, hi) - p, axis=1))) * 1.01
        near = max(far * 1e-3, 1e-4)
        view = transforms.look_at(p, p + d, (0, 1, 0))
        proj = transforms.perspective(2 * light.cutoff_angle, 1.0, near, far)
        cutoff, beam = math.radians(light.cutoff_angle), math.radians(light.beam_width)
        uniforms = dict(
            light_kind=SPOT,
            light_dir=d,
            light_pos=p,
            light_power=light.intensity,
            light_cutoff=cutoff,
            light_beam=beam,
            light_tan_half=math.tan(cutoff),
        )
        # Flux into the cone is at most I_max * 2 pi (1 - cos cutoff).
        max_flux = float(np.max(light.intensity)) * 2 * math.pi * (1 - math.cos(cutoff))
    else:
        raise TypeError(
            f"light_view takes a directional or spot light, not "
            f"{type(light).__name__} (light_views takes every kind)"
        )
    return LightView(uniforms["light_kind"], proj @ view, uniforms, max_flux)


def _sun_view(light: DirectionalLight, lo, hi, centre: np.ndarray, half: float) -> LightView:
    """The sun's orthographic view of the square of half side `half` across its direction
    around `centre`, reaching from in front of the scene box [lo, hi] (towards the sun) to
    behind it, so that every occluder between a point of the square and the sun is in it."""
    d = light.direction
    radius = max(float(np.linalg.norm(np.asarray(hi) - lo)) / 2, 1e-6)
    along = (transforms.box_corners(lo, hi) - centre) @ d  # the scene's depth along d
    margin = 0.25 * radius
    eye = centre + d * (float(along.min()) - margin)
    view = transforms.look_at(eye, eye + d, (0, 1, 0))
    proj = transforms.orthographic(
        half, half, 0.5 * margin, float(along.max() - along.min()) + 1.5 * margin
    )
    # Every RSM texel covers (2 half / N)^2 perpendicular to the light (set per RSM size).
    uniforms = {
        "light_kind": DIRECTIONAL,
        "light_dir": d,
        "light_pos": eye,
        "light_power": light.irradiance,
        "light_half_extent": half,
    }
    max_flux = float(np.max(light.irradiance)) * (2 * half) ** 2
    return LightView(DIRECTIONAL, proj @ view, uniforms, max_flux)


def cascade_views(
    light: DirectionalLight, lo, hi, camera, aspect: float, count: int, texels: int
) -> list[LightView]:
    """A sun's shadow views fitted to what `camera` (image width / height `aspect`) sees of
    the box [lo, hi]: `count` cascades, nearest first (lpv/shadow_cascades.py), each a
    texel-snapped square of `texels`^2 that the direct pass picks per pixel. Their uniforms
    number them: light_cascade c of light_cascades (view_groups keeps them together)."""
    fits = shadow_cascades.cascade_fits(camera, aspect, lo, hi, light.direction, count, texels)
    basis = shadow_cascades.light_basis(light.direction)
    views = []
    for c, (centre, half) in enumerate(fits):
        view = _sun_view(light, lo, hi, basis.T @ centre, half)
        view.uniforms.update(light_cascade=c, light_cascades=count)
        views.append(view)
    return views


def shadow_views(
    light, own: list[LightView], lo, hi, camera, aspect: float, cascades: int, texels: int
) -> list[LightView]:
    """The views a light's shadow maps are rendered from for the direct light: a sun's
    cascades fitted to the camera (cascade_views) unless `cascades` is 0, else the light's
    own views of the whole scene, `own` (light_views). A sun's are remembered for the last
    camera, as light_views remembers (fitting costs about 0.5 ms of numpy a cascade)."""
    if not (cascades and isinstance(light, DirectionalLight)):
        return own
    key = (
        tuple((k, np.asarray(v).tobytes()) for k, v in sorted(vars(light).items())),
        np.asarray(lo, np.float64).tobytes(),
        np.asarray(hi, np.float64).tobytes(),
        tuple(
            np.asarray(getattr(camera, k), np.float64).tobytes()
            for k in ("position", "target", "up", "fov")
        ),
        float(aspect),
        cascades,
        texels,
    )
    views = _CASCADES.get(key)
    if views is None:
        if len(_CASCADES) >= 16:  # a moving camera: forget the old frames' views
            _CASCADES.clear()
        views = _CASCADES[key] = cascade_views(light, lo, hi, camera, aspect, cascades, texels)
    return views


_CASCADES: dict = {}
