"""Lights and field of view from the command line (render, view, reference, compare, bench).

    --sun AZIMUTH,ELEVATION[,IRRADIANCE]
        a directional light from the compass bearing AZIMUTH [degrees, 0 = from -z ("north"),
        90 = from +x ("east"), as seen from above with +y up], ELEVATION degrees above the
        horizon (0 < e <= 90), IRRADIANCE W/m^2 on a surface facing it (default 3).
    --light point:X,Y,Z:INTENSITY
        a point light with shadows at X,Y,Z; INTENSITY W/sr (one number, or R,G,B).
    --light spot:X,Y,Z:TX,TY,TZ:INTENSITY[:CUTOFF[,BEAM]]
        a spot light at X,Y,Z aimed at the point TX,TY,TZ; INTENSITY W/sr on its axis (one
        number or R,G,B); CUTOFF the cone's half-angle in degrees (default 30), BEAM the
        half-angle of full intensity inside it (default 0.75 CUTOFF), as Mitsuba's spot.

They add to the scene's lights; --no-file-lights drops the scene's own first. A scene left
with no light and no emissive surface gets scene/first_view's light.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError
from .scene.model import Camera, DirectionalLight, PointLight, SpotLight

DEFAULT_IRRADIANCE = 3.0
DEFAULT_CUTOFF = 30.0


def add_arguments(p) -> None:
    p.add_argument(
        "--sun",
        action="append",
        default=[],
        metavar="AZIMUTH,ELEVATION[,IRRADIANCE]",
        help="add a sun: compass azimuth (0: from -z, 90: from +x) and elevation in "
        "degrees, irradiance W/m^2 (3); repeatable",
    )
    p.add_argument(
        "--light",
        action="append",
        default=[],
        metavar="SPEC",
        help="add a light: point:X,Y,Z:INTENSITY or "
        "spot:X,Y,Z:TX,TY,TZ:INTENSITY[:CUTOFF[,BEAM]] (W/sr, degrees); "
        "repeatable",
    )
    p.add_argument(
        "--no-file-lights",
        action="store_true",
        help="drop the scene's own lights (keep --sun/--light ones)",
    )
    p.add_argument(
        "--fov",
        type=float,
        default=None,
        help="vertical field of view in degrees (default: the camera's)",
    )


def _numbers(text: str, what: str, counts: tuple) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) not in counts or not all(math.isfinite(v) for v in values):
        want = " or ".join(str(c) for c in counts)
        raise InputError(f"{what} {text!r} is not {want} comma-separated numbers")
    return values


def _intensity(text: str, what: str) -> tuple:
    values = _numbers(text, f"{what} intensity", (1, 3))
    if any(v < 0 for v in values):
        raise InputError(f"{what} intensity {text!r} must not be negative")
    return tuple(values * 3 if len(values) == 1 else values)


def parse_sun(text: str) -> DirectionalLight:
    values = _numbers(text, "--sun", (2, 3))
    azimuth, elevation = map(math.radians, values[:2])
    irradiance = values[2] if len(values) == 3 else DEFAULT_IRRADIANCE
    if not 0 < values[1] <= 90:
        raise InputError(f"--sun {text!r}: elevation must be in (0, 90] degrees")
    if irradiance < 0:
        raise InputError(f"--sun {text!r}: irradiance must not be negative")
    towards_sun = (
        math.sin(azimuth) * math.cos(elevation),
        math.sin(elevation),
        -math.cos(azimuth) * math.cos(elevation),
    )
    return DirectionalLight(direction=tuple(-v for v in towards_sun), irradiance=(irradiance,) * 3)


def parse_light(text: str):
    kind, _, rest = str(text).partition(":")
    parts = rest.split(":") if rest else []
    if kind == "point":
        if len(parts) != 2:
            raise InputError(f"--light {text!r} is not point:X,Y,Z:INTENSITY")
        position = _numbers(parts[0], "--light point position", (3,))
        return PointLight(position=position, intensity=_intensity(parts[1], "--light point"))
    if kind == "spot":
        if len(parts) not in (3, 4):
            raise InputError(
                f"--light {text!r} is not spot:X,Y,Z:TX,TY,TZ:INTENSITY[:CUTOFF[,BEAM]]"
            )
        position = np.array(_numbers(parts[0], "--light spot position", (3,)))
        target = np.array(_numbers(parts[1], "--light spot target", (3,)))
        intensity = _intensity(parts[2], "--light spot")
        cone = (
            [DEFAULT_CUTOFF] if len(parts) == 3 else _numbers(parts[3], "--light spot cone", (1, 2))
        )
        if np.allclose(position, target):
            raise InputError(f"--light {text!r}: the spot's target is its position")
        beam = cone[1] if len(cone) == 2 else 0.75 * cone[0]
        if not (0 < cone[0] < 90 and 0 <= beam <= cone[0]):
            raise InputError(f"--light {text!r}: needs 0 < CUTOFF < 90 and 0 <= BEAM <= CUTOFF")
        return SpotLight(
            position=position,
            direction=target - position,
            intensity=intensity,
            cutoff_angle=cone[0],
            beam_width=beam,
        )
    raise InputError(f"--light {text!r}: the kind must be point or spot (point:..., spot:...)")


def parsed(args) -> list:
    """The --sun and --light lights (parsed before anything is loaded or rendered)."""
    return [parse_sun(t) for t in getattr(args, "sun", None) or []] + [
        parse_light(t) for t in getattr(args, "light", None) or []
    ]


def apply(scene, args, lights: list) -> None:
    """--no-file-lights, the extra `lights`, --fov; then first_view's light if the scene has
    no light at all."""
    from .scene import first_view

    if getattr(args, "no_file_lights", False):
        scene.lights = []
    scene.lights = list(scene.lights) + list(lights)
    fov = getattr(args, "fov", None)
    if fov is not None:
        if not 0 < fov < 180:
            raise InputError(f"--fov {fov:g} must be between 0 and 180 degrees")
        c = scene.camera
        scene.camera = Camera(position=c.position, target=c.target, up=c.up, fov=fov)
    if not scene.lights and not any(max(m.emission) > 0 for m in scene.materials):
        scene.lights = [first_view.first_light(scene, scene.camera)]
