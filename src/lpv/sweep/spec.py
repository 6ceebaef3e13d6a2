"""A sweep spec (TOML) read into a list of jobs: scenes x cameras x frames x settings rows.

    size = "128x128"                 # every job's image (Settings width/height)
    scenes = ["cornell", "room.glb"] # built-in names or files, relative to the spec
    cameras = ["default", "door"]    # presets ("default": the scene's own), or tables
                                     # {name, eye = [x, y, z], target = [x, y, z], fov}
    frames = 4                       # optional: frames 0..3 of the scene's animation,
    fps = 24                         # frame i posed at t = i / fps (or a list of indices)

    [settings]                       # Settings fields shared by every job
    grid = 32
    [grid]                           # axes: every combination is a settings row
    occlusion = [false, true]
    [[variants]]                     # explicit rows, each combined with every [grid] row;
    bounces = 2                      # "reference_bounces" sets the reference's bounces
    reference_bounces = 2
    [reference]                      # optional: a Mitsuba reference and a compare JSON
    spp = 128                        # per job; bounces default to the job's own
    seed = 0

A field that is not a Settings field is an error of the spec (exit 2); a value that
Settings refuses (grid = 1) fails only the jobs that have it. "default" as a value leaves
a field at the Settings default (TOML has no null: iterations, cascades, exposure).
"""

from __future__ import annotations

import dataclasses
import itertools
import sys
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..settings import Settings, parse_size

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

SETTINGS_FIELDS = tuple(f.name for f in dataclasses.fields(Settings))
_FIELD_DEFAULTS = {f.name: f.default for f in dataclasses.fields(Settings)}
TOP_KEYS = {
    "size",
    "scenes",
    "cameras",
    "frames",
    "fps",
    "settings",
    "grid",
    "variants",
    "reference",
}
REFERENCE_KEYS = {"spp", "seed", "bounces"}
ROW_KEYS = set(SETTINGS_FIELDS) | {"reference_bounces"}
DEFAULT = "default"


@dataclass(frozen=True)
class CameraSpec:
    """A preset of the scene (`eye` None; "default" is the scene's own camera) or an
    explicit eye and target."""

    name: str = DEFAULT
    eye: tuple | None = None
    target: tuple | None = None
    fov: float | None = None


@dataclass(frozen=True)
class Reference:
    spp: int
    bounces: int
    seed: int = 0


@dataclass(frozen=True)
class Job:
    """One render: a scene (name or absolute path) from one camera at one frame (None: the
    still scene), with Settings fields `settings` (validated when the job is keyed) and an
    optional reference to compare with. `swept` are the fields that vary across the rows,
    for the summary's labels."""

    scene: str
    camera: CameraSpec
    frame: int | None
    fps: float
    settings: dict
    reference: Reference | None
    swept: tuple = field(default=())

    @property
    def label(self) -> str:
        """What distinguishes this job's settings from the other rows': 'occlusion=False'."""
        parts = [f"{k}={v}" for k, v in self.swept_values().items()]
        if self.reference is not None and "reference_bounces" in self.swept:
            parts.append(f"ref_bounces={self.reference.bounces}")
        return " ".join(parts) or "defaults"

    def swept_values(self) -> dict:
        """The swept Settings fields' values ("default" where that is None: the renderer
        chooses, e.g. iterations = the grid size)."""
        values = {
            k: self.settings.get(k, _FIELD_DEFAULTS[k]) for k in self.swept if k in SETTINGS_FIELDS
        }
        return {k: DEFAULT if v is None else v for k, v in values.items()}

    def make_settings(self) -> Settings:
        return Settings(**self.settings)


def _fail(path: Path, message: str):
    raise InputError(f"{path}: {message}")


def _rows(path: Path, spec: dict) -> tuple[list[dict], tuple]:
    """The settings rows (each [[variants]] entry combined with every [grid] combination)
    and the keys that vary across them."""
    base = _table(path, spec, "settings")
    axes = _table(path, spec, "grid")
    variants = spec.get("variants", [{}])
    if not isinstance(variants, list) or not all(isinstance(v, dict) for v in variants):
        _fail(path, "[[variants]] must be a list of tables")
    for where, table in [("[settings]", base), ("[grid]", axes)] + [
        (f"[[variants]] {i + 1}", v) for i, v in enumerate(variants)
    ]:
        unknown = sorted(set(table) - ROW_KEYS)
        if unknown:
            _fail(
                path,
                f"{where}: {', '.join(unknown)} is not a Settings field "
                f"(fields: {', '.join(SETTINGS_FIELDS)})",
            )
    for name, values in axes.items():
        if not isinstance(values, list) or not values:
            _fail(path, f"[grid] {name} must be a non-empty list of values")
    names = list(axes)
    combos = [dict(zip(names, values)) for values in itertools.product(*axes.values())]
    rows = [{**base, **variant, **combo} for variant in variants for combo in combos]
    swept = tuple(
        k
        for k in dict.fromkeys(itertools.chain(*rows))
        if len({repr(r.get(k, DEFAULT)) for r in rows}) > 1
    )
    return rows, swept


def _table(path: Path, spec: dict, name: str) -> dict:
    value = spec.get(name, {})
    if not isinstance(value, dict):
        _fail(path, f"[{name}] must be a table")
    return value


def _cameras(path: Path, spec: dict) -> list[CameraSpec]:
    out = []
    for item in spec.get("cameras", [DEFAULT]):
        if isinstance(item, str):
            out.append(CameraSpec(item))
        elif isinstance(item, dict) and {"eye", "target"} <= set(item) <= {
            "name",
            "eye",
            "target",
            "fov",
        }:
            vectors = [item["eye"], item["target"]]
            if not all(isinstance(v, list) and len(v) == 3 for v in vectors):
                _fail(path, f"camera {item}: eye and target must be [x, y, z]")
            out.append(
                CameraSpec(
                    str(item.get("name", f"eye{item['eye']}")),
                    tuple(item["eye"]),
                    tuple(item["target"]),
                    item.get("fov"),
                )
            )
        else:
            _fail(
                path,
                f"camera {item!r} is neither a preset name nor a table with eye and "
                "target (and optional name, fov)",
            )
    return out


def _frames(path: Path, spec: dict) -> tuple[list, float]:
    frames, fps = spec.get("frames"), spec.get("fps", 24.0)
    if not isinstance(fps, (int, float)) or isinstance(fps, bool) or not 0 < fps < float("inf"):
        _fail(path, f"fps must be a positive number, got {fps!r}")
    if frames is None:
        return [None], float(fps)
    if isinstance(frames, int) and not isinstance(frames, bool) and frames >= 1:
        return list(range(frames)), float(fps)
    if (
        isinstance(frames, list)
        and frames
        and all(isinstance(f, int) and not isinstance(f, bool) and f >= 0 for f in frames)
    ):
        return list(frames), float(fps)
    _fail(path, f"frames must be a count >= 1 or a list of frame indices, got {frames!r}")


def _scenes(path: Path, spec: dict) -> list[str]:
    from ..scene import BUILTIN

    scenes = spec.get("scenes")
    if not isinstance(scenes, list) or not scenes or not all(isinstance(s, str) for s in scenes):
        _fail(path, "scenes must be a non-empty list of built-in names or files")
    # Files relative to the spec, made absolute so that every worker finds them on the
    # shared folder; a missing one fails its own jobs, not the spec.
    return [s if s in BUILTIN else str((path.parent / s).resolve()) for s in scenes]


def _reference(path: Path, spec: dict) -> dict | None:
    ref = spec.get("reference")
    if ref is None:
        return None
    if not isinstance(ref, dict) or set(ref) - REFERENCE_KEYS:
        _fail(path, f"[reference] takes {', '.join(sorted(REFERENCE_KEYS))}")
    for name in ref:
        value = ref[name]
        if not isinstance(value, int) or isinstance(value, bool) or value < (name == "spp"):
            _fail(
                path,
                f"[reference] {name} must be an integer >= {int(name == 'spp')}, got {value!r}",
            )
    if "spp" not in ref:
        _fail(path, "[reference] needs spp")
    if ref["spp"] < 2 or ref["spp"] % 2:
        _fail(
            path,
            f"[reference] spp must be even and at least 2 (two halves of spp/2), got {ref['spp']}",
        )
    return ref


def _job_settings(width: int, height: int, row: dict) -> dict:
    out = {"width": width, "height": height}
    out.update({k: v for k, v in row.items() if k in SETTINGS_FIELDS and v != DEFAULT})
    return out


def load_spec(path: str | Path) -> list[Job]:
    """The jobs of the spec at `path`, in a stable order (scene, camera, frame, row)."""
    path = Path(path)
    try:
        spec = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read sweep spec {path}: {exc.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    unknown = sorted(set(spec) - TOP_KEYS)
    if unknown:
        _fail(path, f"unknown key {', '.join(unknown)} (keys: {', '.join(sorted(TOP_KEYS))})")
    width, height = parse_size(spec.get("size", "640x360"))
    rows, swept = _rows(path, spec)
    ref = _reference(path, spec)
    frames, fps = _frames(path, spec)
    jobs = []
    for scene, camera, frame, row in itertools.product(
        _scenes(path, spec), _cameras(path, spec), frames, rows
    ):
        settings = _job_settings(width, height, row)
        reference = None
        if ref is not None:
            bounces = row.get("reference_bounces", ref.get("bounces", settings.get("bounces", 1)))
            reference = Reference(ref["spp"], bounces, ref.get("seed", 0))
        jobs.append(Job(scene, camera, frame, fps, settings, reference, swept))
    return jobs
