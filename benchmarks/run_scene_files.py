"""Scene files: how long a large glTF and OBJ take to load, and what alpha masks cost a frame.

    .venv/bin/python benchmarks/run_scene_files.py [--triangles N] [--frames N] [--out FILE.json]

Builds (with trimesh, in a temporary folder) one wavy sheet of N triangles with normals,
UVs and a 1024^2 RGBA base-colour texture whose alpha punches round holes, under a node
transform with a non-uniform scale: as .glb (alphaMode MASK) and as .obj + .mtl (map_Kd,
map_d). Times trimesh alone and lpv.load_scene (median of 3 loads each), then renders the
loaded glTF scene with its mask and with the same material made opaque, frames interleaved.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import trimesh
from common import write_report
from PIL import Image

import lpv
from lpv.gpu.context import renderer_name
from lpv.scene.model import Scene
from lpv.tooling.bench import run_bench


def sheet(triangles: int) -> tuple[trimesh.Trimesh, np.ndarray]:
    """A wavy square sheet of about `triangles` triangles and its UVs."""
    n = max(1, int(round(np.sqrt(triangles / 2))))
    u, v = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    height = 0.05 * np.sin(12 * u) * np.cos(9 * v)
    vertices = np.column_stack([u.ravel() * 2 - 1, v.ravel() * 2 - 1, height.ravel()])
    corner = (np.arange(n)[None, :] + (n + 1) * np.arange(n)[:, None]).ravel()
    faces = np.vstack(
        [
            np.column_stack([corner, corner + 1, corner + n + 2]),
            np.column_stack([corner, corner + n + 2, corner + n + 1]),
        ]
    )
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    _ = mesh.vertex_normals  # computed once, so that the files carry normals
    return mesh, np.column_stack([u.ravel(), v.ravel()])


def texture() -> Image.Image:
    y, x = np.mgrid[0:1024, 0:1024] / 1024.0
    rgba = np.zeros((1024, 1024, 4), np.uint8)
    rgba[..., 0], rgba[..., 1], rgba[..., 2] = 200 * x + 40, 120, 200 * y + 40
    holes = ((x * 8) % 1 - 0.5) ** 2 + ((y * 8) % 1 - 0.5) ** 2 < 0.3**2
    rgba[..., 3] = np.where(holes, 0, 255)
    return Image.fromarray(rgba, "RGBA")


def write_files(folder: Path, triangles: int) -> tuple[Path, Path, int]:
    mesh, uv = sheet(triangles)
    image = texture()
    material = trimesh.visual.material.PBRMaterial(
        baseColorTexture=image, alphaMode="MASK", alphaCutoff=0.5
    )
    mesh.visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    transform = np.diag([3.0, 1.0, 2.0, 1.0])
    scene = trimesh.Scene()
    scene.add_geometry(mesh, transform=transform)
    glb = folder / "sheet.glb"
    scene.export(glb, include_normals=True)

    image.convert("RGB").save(folder / "colour.png")
    image.getchannel("A").save(folder / "mask.png")
    (folder / "sheet.mtl").write_text("newmtl sheet\nKd 1 1 1\nmap_Kd colour.png\nmap_d mask.png\n")
    obj = folder / "sheet.obj"
    with obj.open("w") as out:
        out.write("mtllib sheet.mtl\nusemtl sheet\n")
        np.savetxt(out, mesh.vertices, fmt="v %.6f %.6f %.6f")
        np.savetxt(out, uv, fmt="vt %.6f %.6f")
        np.savetxt(out, mesh.vertex_normals, fmt="vn %.6f %.6f %.6f")
        corners = np.repeat(np.asarray(mesh.faces) + 1, 3, axis=1)  # v/vt/vn share indices
        np.savetxt(out, corners, fmt="f %d/%d/%d %d/%d/%d %d/%d/%d")
    return glb, obj, len(mesh.faces)


def median_time(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--triangles", type=int, default=250_000)
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--out", default=None, help="JSON file (default: print only)")
    args = parser.parse_args()
    report = {}
    with tempfile.TemporaryDirectory() as tmp:
        glb, obj, triangles = write_files(Path(tmp), args.triangles)
        report["triangles"] = triangles
        for name, path in (("glb", glb), ("obj", obj)):
            report[f"{name}_mib"] = path.stat().st_size / 2**20
            report[f"{name}_trimesh_s"] = median_time(
                lambda path=path: trimesh.load(str(path), force="scene", process=False)
            )
            report[f"{name}_load_scene_s"] = median_time(lambda path=path: lpv.load_scene(path))
        scene = lpv.load_scene(glb)
    opaque = Scene(
        scene.meshes,
        [replace(m, opacity=None) for m in scene.materials],
        scene.lights,
        scene.camera,
        scene.name + "-opaque",
    )
    settings = lpv.Settings(width=640, height=360, iterations=8)
    renderer = lpv.Renderer(settings)
    runs = {"masked": [], "opaque": []}
    for _ in range(3):  # interleaved against the machine's drift
        for label, s in (("masked", scene), ("opaque", opaque)):
            runs[label].append(run_bench(s, settings, args.frames, renderer)["median_ms"])
    for label, medians in runs.items():
        report[f"{label}_ms"] = {p: statistics.median(m[p] for m in medians) for p in medians[0]}
    report["renderer"] = renderer_name(renderer.ctx)
    print(json.dumps(report, indent=2))
    write_report(args.out, report)


if __name__ == "__main__":
    main()
