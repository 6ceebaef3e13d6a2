"""Where the cascades of light volumes sit: nested camera-centred grids, snapped to whole cells.

Cascade 0 is the finest. Cascade i has the extent E / 2^(C-1-i), so each is half the extent
of the next coarser one; all have n^3 cells. Each is centred a quarter of its extent in
front of the camera (pushed forward along the view direction: what the camera sees lies
mostly ahead of it), clamped so that it does not reach more than one cell past the scene's
bounds (cells outside the scene would hold nothing), and then snapped: its origin is a
whole multiple of its own cell size in world space. A camera that moves by a fraction of a
cell therefore leaves every grid where it was, and one that moves by more moves it by whole
cells only, so the light in the volume does not swim or flicker from frame to frame.

Because each origin is a whole multiple of its cell size and a parent's cell is twice its
child's, every cell of a nested grid lies inside exactly one cell of its parent.

Light is split between the cascades by how long it has travelled: a step moves light at
most one cell, so after k steps of a cascade of cell h it has gone at most k h, and in a
grid of cells twice as large a step takes it twice as far. A point's finest cascade gives
the light of its first NEAR_STEPS steps, each coarser one the light of its steps after
far_from(NEAR_STEPS) up to NEAR_STEPS, and the coarsest all its steps after
far_from(NEAR_STEPS): each stretch of the light's path from one cascade, the next stretch
from the next, whose cells are twice as large. The stretches meet where a coarser grid's
light has got as far as the finer one's at its last step: the bulk of the light moves about
a third of a cell a step, so after NEAR_STEPS / 3 steps of its own (tests/test_reference.py).
Nested cascades so need only NEAR_STEPS steps, and a nested cascade takes in, through its
faces, its parent's light of its first far_from(NEAR_STEPS) steps (the light from outside
it of the same stretch). Why these numbers (measured in the numpy oracle):
docs/propagation.md#cascades-inflow-near-and-far-light. CascadeSchedule is where this
split is decided for a frame (FramePlan holds it); the passes and the GLSL take its numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .grid import Grid
from .scene.model import Camera

PUSH = 0.25  # the cascade centre lies this fraction of its extent ahead of the camera
# Spare cells on each side of the scene in the coarsest cascade: one for the VPLs' half-cell
# offset along their normals, one for snapping, which shifts the grid by up to a cell.
SPARE_CELLS = 2


DEFAULT_COUNT = 3  # CryEngine's: nested around a camera inside the scene
# Cascades beyond the scene: the coarsest spans 2^BEYOND times the scene (and its spare
# cells), each finer one half the next. In 32 steps a grid carries light some 12-16 of its
# cells; one twice the scene's size carries it twice as far, and the default count adds it
# to the grids that cover the scene, whose cells stay as they were
# (docs/propagation.md#why-a-cascade-beyond-the-scene-beyond--1). Light that leaves the
# scene's bounds is dropped (Grid.cells_around), so that it does not wander back in.
BEYOND = 1
# Steps of a nested cascade's own stretch of path (see above): 12 keeps the fine stretch
# within the reach where one grid follows the exact value
# (docs/propagation.md#why-near_steps--12).
NEAR_STEPS = 12


def near_steps(steps: int) -> int:
    """A nested cascade's steps when the coarsest takes `steps`: NEAR_STEPS, or fewer when
    fewer are asked for (far_from rounds the coarser one's stretch to a whole step)."""
    return max(min(NEAR_STEPS, steps), 0)


def far_from(near: int) -> int:
    """The steps of a cascade's light that finer cascades (of `near` steps) take: its light
    after them is its far light. The propagated light moves on about a third of a cell a
    step after a start, so a grid of cells twice as large takes its light as far as a finer
    one's `near` steps after about near / 3 of its own (measured, see above)."""
    return near // 3


@dataclass(frozen=True)
class Stretch:
    """One cascade's part of the light's path: it propagates `steps` steps; a nested one
    takes in, through its faces, the light of `parent` (the next coarser cascade) of that
    one's first `far_from` steps; with more than one cascade, its light after its first
    `far_from` steps is kept apart as its far light (`far_from` None: one volume)."""

    steps: int
    parent: int | None
    far_from: int | None


@dataclass(frozen=True)
class CascadeSchedule:
    """The split of the light's path between `count` nested cascades (finest first) whose
    coarsest propagates `steps` steps: the one place that decides each cascade's steps,
    inflow parent and near/far split (the module's docstring derives it). The passes and
    the GLSL read what it decided; reference/cascades.py is the lookup's oracle."""

    steps: int
    count: int

    @property
    def near(self) -> int:
        """A nested cascade's steps."""
        return near_steps(self.steps)

    @property
    def nested(self) -> int | None:
        """The nested cascades' steps, for reports; None for one volume, which nests in
        nothing."""
        return self.near if self.count > 1 else None

    @property
    def far_from(self) -> int | None:
        """The steps after which a cascade's light is its far light, the light its finer
        cascades did not take; None for one volume."""
        return far_from(self.near) if self.count > 1 else None

    def stretch(self, c: int) -> Stretch:
        coarsest = c == self.count - 1
        return Stretch(
            self.steps if coarsest else self.near, None if coarsest else c + 1, self.far_from
        )

    @property
    def stretches(self) -> tuple[Stretch, ...]:
        """Per cascade, finest first."""
        return tuple(self.stretch(c) for c in range(self.count))


def nested_steps(steps: int, volumes: int) -> int | None:
    """The steps the nested cascades of a frame with `volumes` light volumes run, for
    reports (CascadeSchedule.nested)."""
    return CascadeSchedule(steps, volumes).nested


def inside(lo, hi, camera: Camera) -> bool:
    """Whether the camera lies among the scene's geometry (inside its bounds)."""
    p = np.asarray(camera.position, np.float64)
    return bool(np.all(p >= np.asarray(lo)) and np.all(p <= np.asarray(hi)))


def default_count(lo, hi, camera: Camera, beyond: int = BEYOND) -> int:
    """Cascades when the settings leave it open: for a camera among the scene's geometry
    DEFAULT_COUNT within the scene, for a camera outside, which sees the whole scene from
    afar, one grid that covers the scene (camera-centred grids would put their finest cells
    in front of it, outside the scene, and raised the error:
    docs/propagation.md#cascade-placement-for-a-camera-outside-the-scene); and `beyond`
    cascades coarser than the scene, for reach (a GI method's GIMethod.beyond())."""
    return (DEFAULT_COUNT if inside(lo, hi, camera) else 1) + beyond


def count_for(requested: int | None, lo, hi, camera: Camera, beyond: int = BEYOND) -> int:
    """The cascades to use: `requested` (Settings.cascades), or the default when None."""
    return requested if requested is not None else default_count(lo, hi, camera, beyond)


def coarsest_extent(lo, hi, n: int, beyond: int = BEYOND) -> float:
    """The default extent of the coarsest cascade: 2^beyond times the whole scene and its
    spare cells."""
    extent = float(np.max(np.asarray(hi, np.float64) - np.asarray(lo, np.float64)))
    extent = extent if extent > 0.0 else 1.0
    return 2**beyond * extent * n / max(n - 2 * SPARE_CELLS, 1)


EXTENT_RANGE = (1e-4, 1e4)  # the coarsest cascade's side, in scene sizes


def place(
    lo,
    hi,
    camera: Camera,
    n: int,
    count: int,
    extent: float | None = None,
    snap: bool = True,
    beyond: int = BEYOND,
) -> list[Grid]:
    """The grids of `count` cascades (finest first); `count` 0 is one grid fitted to the
    scene's bounds, not following the camera (the single-volume renderer). The coarsest
    spans `extent`, or coarsest_extent(beyond)."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    if count == 0:
        return [Grid.fit(lo, hi, n)]
    coarsest = float(extent) if extent is not None else coarsest_extent(lo, hi, n, beyond)
    scene = float(np.max(hi - lo)) or 1.0
    if not EXTENT_RANGE[0] * scene <= coarsest <= EXTENT_RANGE[1] * scene:
        # Cells far below the scene's float32 precision, or the scene inside one cell.
        raise InputError(
            f"cascade extent {coarsest:g} is out of range for a scene "
            f"{scene:.3g} across ({EXTENT_RANGE[0]:g} to {EXTENT_RANGE[1]:g} "
            f"times its size)"
        )
    grids = []
    for i in range(count):
        size = coarsest / 2 ** (count - 1 - i)
        h = size / n
        centre = np.asarray(camera.position, np.float64) + PUSH * size * camera.forward
        # Along an axis where the cascade is larger than the scene it is centred on it;
        # elsewhere it stays within a cell of the scene's bounds.
        low, high = lo + 0.5 * size - h, hi - 0.5 * size + h
        centre = np.where(low > high, (lo + hi) / 2, np.clip(centre, low, high))
        origin = centre - 0.5 * size
        if snap:
            origin = np.floor(origin / h) * h
        grids.append(Grid(tuple(float(x) for x in origin), h, int(n)))
    return grids
