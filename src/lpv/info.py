"""`lpv info FILE|SCENE`: what a scene holds, as text lines (nothing is rendered)."""

from __future__ import annotations

import numpy as np

from .scene.model import DirectionalLight, PointLight, SpotLight


def _v(a) -> str:
    return "(" + ", ".join(f"{float(x):.3g}" for x in np.asarray(a).reshape(-1)) + ")"


def _light(light) -> str:
    if isinstance(light, DirectionalLight):
        return f"directional along {_v(light.direction)}, irradiance {_v(light.irradiance)} W/m^2"
    if isinstance(light, SpotLight):
        return (
            f"spot at {_v(light.position)} along {_v(light.direction)}, "
            f"intensity {_v(light.intensity)} W/sr, cone {light.beam_width:.3g}-"
            f"{light.cutoff_angle:.3g} deg"
        )
    if isinstance(light, PointLight):
        shadows = "" if light.shadows else ", no shadows"
        return f"point at {_v(light.position)}, intensity {_v(light.intensity)} W/sr{shadows}"
    return type(light).__name__


def _material(m) -> str:
    maps = []
    if m.texture is not None:
        maps.append(f"base colour {m.texture.shape[1]}x{m.texture.shape[0]}")
    if m.metal_rough is not None:
        maps.append(f"metallicRoughness {m.metal_rough.shape[1]}x{m.metal_rough.shape[0]}")
    if m.normal_map is not None:
        maps.append(f"normal {m.normal_map.shape[1]}x{m.normal_map.shape[0]}")
    if m.opacity is not None:
        maps.append(
            f"alpha mask {m.opacity.shape[1]}x{m.opacity.shape[0]} (cutoff {m.alpha_cutoff:g})"
        )
    text = (
        f"{m.name}: albedo {_v(m.albedo)}, roughness {m.roughness:.3g}, metallic {m.metallic:.3g}"
    )
    if max(m.emission) > 0:
        text += f", emission {_v(m.emission)} W/(m^2 sr)"
    return text + (f"; textures: {', '.join(maps)}" if maps else "; no textures")


def describe(scene, added_light=None) -> list[str]:
    """Lines listing meshes, triangles, materials (with their textures), lights, cameras,
    bounds and exposure. `added_light`: the light lpv adds to a scene without any."""
    lo, hi = scene.bounds()
    lines = [f"scene {scene.name}"]
    total = sum(m.triangle_count for m in scene.meshes)
    lines.append(f"meshes: {len(scene.meshes)}, triangles: {total}")
    lines += [f"  {m.name}: {m.triangle_count} triangles" for m in scene.meshes]
    lines.append(f"materials: {len(scene.materials)}")
    lines += [f"  {_material(m)}" for m in scene.materials]
    lines.append(f"lights: {len(scene.lights)}")
    lines += [f"  {_light(light)}" for light in scene.lights]
    if added_light is not None:
        lines.append(f"  none in the file; lpv adds: {_light(added_light)}")
    names = {id(c): n for n, c in scene.cameras.items()}
    lines.append(f"cameras: {len(scene.cameras)}")
    for name, c in scene.cameras.items():
        lines.append(
            f"  {name}: at {_v(c.position)} looking along {_v(c.forward)}, "
            f"fov {c.fov:.3g} deg" + (" (default)" if c is scene.camera else "")
        )
    if id(scene.camera) not in names:
        c = scene.camera
        lines.append(
            f"  default view: at {_v(c.position)} looking at {_v(c.target)}, fov {c.fov:.3g} deg"
        )
    lines.append(f"bounds: {_v(lo)} to {_v(hi)}, size {_v(hi - lo)}")
    lines.append(
        "exposure: automatic (metered)"
        if scene.exposure is None
        else f"exposure: {scene.exposure:g}"
    )
    return lines
