"""Cost of a shadowed point light (six cube faces: six shadow maps, six RSMs) against a spot
light at the same place, in the `lamp` scene at 640x360, frames interleaved in one process
so that both see the same machine speed; per-pass medians.

    .venv/bin/python benchmarks/run_point_shadow.py [--frames N] [--out FILE.json]

The spot hangs where the lamp does, pointing down with cornell's cone (cutoff 60 degrees,
beam 50), so its shadow map and RSM see less of the rooms than the lamp's six faces.
Runs with the default cascades (3: the camera is inside the rooms) and with one volume
fitted to the scene (cascades 0: one set of RSMs).
"""

from __future__ import annotations

import platform
import statistics

from common import frame_arguments, image_size, write_report

import lpv

PASSES = ("shadow", "rsm", "inject", "geometry", "direct", "frame")
_BYTES = {"f1": 1, "f2": 2, "f4": 4}


def _lights(scene):
    point = scene.lights[0]
    spot = lpv.SpotLight(
        position=point.position,
        direction=(0, -1, 0),
        intensity=point.intensity,
        cutoff_angle=60.0,
        beam_width=50.0,
    )
    return {"point": point, "spot": spot}


def _texture_bytes(tex) -> int:
    w, h = tex.size
    return w * h * tex.components * _BYTES.get(tex.dtype, 4)


def _map_bytes(renderer, frame, frame_lights) -> dict:
    """GPU memory of this frame's shadow maps and RSMs (all cascades' RSM views)."""
    views = frame.info["lights"]
    passes = renderer.resources.shadow
    mapped = sum(not isinstance(light, lpv.PointLight) or light.shadows for light in frame_lights)
    shadow = passes.maps[:mapped]  # one map (a point light's: its faces' atlas) per light
    rsms = renderer.resources.rsm.maps[: frame.info["rsm_maps"]]  # rendered this frame
    return {
        "shadow_views": views,
        "shadow_bytes": sum(_texture_bytes(t) for t in shadow),
        "rsms": len(rsms),
        "rsm_bytes": sum(
            _texture_bytes(t)
            for r in rsms
            for t in (r.flux, r.normal, r.position, r.albedo, r.depth)
        ),
    }


def main():
    parser = frame_arguments(10)
    args = parser.parse_args()
    width, height = image_size(args)
    scene = lpv.load_scene("lamp")
    lights = _lights(scene)
    results = []
    for cascades in (None, 0):
        settings = lpv.Settings(width=width, height=height, cascades=cascades, gi="lpv")
        renderer = lpv.Renderer(settings)
        samples = {name: [] for name in lights}
        memory = {}
        for i in range(args.frames + 1):  # the first frame of each is a warm-up
            for name, light in lights.items():
                scene.lights = [light]
                frame = renderer.render(scene, image=True, aovs=())
                if i > 0:
                    samples[name].append(frame.timings)
                memory[name] = _map_bytes(renderer, frame, scene.lights)
                grids = len(frame.grids)
        renderer.release()
        for name in lights:
            results.append(
                {
                    "light": name,
                    "cascades": grids,
                    "frames": args.frames,
                    "median_ms": {
                        p: statistics.median(t[p] for t in samples[name]) for p in PASSES
                    },
                    "memory": memory[name],
                    "renderer": frame.info["renderer"],
                    "timing": frame.info["timing"],
                }
            )
    print(
        f"{results[0]['renderer']}, {results[0]['timing']}, {width}x{height}, "
        f"median of {args.frames} interleaved frames, ms\n"
    )
    print("| light | cascades | " + " | ".join(PASSES) + " | shadow + rsm | maps MiB |")
    print("|---|---|" + "---|" * (len(PASSES) + 2))
    for r in results:
        m, mem = r["median_ms"], r["memory"]
        mib = (mem["shadow_bytes"] + mem["rsm_bytes"]) / 2**20
        print(
            f"| {r['light']} | {r['cascades']} | "
            + " | ".join(f"{m[p]:.1f}" for p in PASSES)
            + f" | {m['shadow'] + m['rsm']:.1f} | {mib:.1f} |"
        )
    write_report(args.out, {"host": platform.node(), "results": results})


if __name__ == "__main__":
    main()
