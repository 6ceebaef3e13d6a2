"""The animated object: a box that circles through the scene, turning as it goes, to show
moving geometry and moving colour bleeding. It is one Mesh of 12 triangles in object space
that moves by its transform (Mesh.transform), so a frame makes no upload and no new GL
objects: the renderer draws the same vertex buffer with another matrix."""

from __future__ import annotations

import math

import numpy as np

from ..scene.model import Material, Mesh, Scene

ALBEDO = (0.1, 0.25, 0.85)  # saturated blue: its bleeding stands out in a red/green/white box


def _unit_cube():
    """24 vertices (4 per face, flat normals) and 12 triangles of [-1, 1]^3."""
    positions, normals, faces = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            u, v = np.roll(n, 1), np.roll(n, 2)  # two axes across the face
            corners = [n + a * u + b * v for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            base = len(positions)
            positions += corners
            normals += [n] * 4
            tri = [[0, 1, 2], [0, 2, 3]]
            if np.dot(np.cross(corners[1] - corners[0], corners[2] - corners[0]), n) < 0:
                tri = [[0, 2, 1], [0, 3, 2]]
            faces += [[base + i for i in t] for t in tri]
    return np.array(positions), np.array(normals), np.array(faces)


class MovingBox:
    def __init__(self, scene: Scene, material_index: int, period_s: float = 8.0):
        lo, hi = scene.bounds()
        extent = hi - lo
        self.centre = np.array([(lo[0] + hi[0]) / 2, lo[1] + 0.3 * extent[1], (lo[2] + hi[2]) / 2])
        self.radius = 0.3 * min(extent[0], extent[2])
        self.half = 0.08 * float(np.min(extent))
        self.period = period_s
        positions, normals, faces = _unit_cube()
        self.mesh = Mesh(
            positions * self.half,
            normals,
            faces,
            ranges=[(0, len(faces), material_index)],
            name="moving box",
            transform=self._pose(0.0),
        )
        self.material = Material("moving box", ALBEDO)

    def _pose(self, t: float) -> np.ndarray:
        a = 2 * math.pi * t / self.period
        c, s = math.cos(a), math.sin(a)
        m = np.eye(4)
        m[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]  # about +y, once per circuit
        m[:3, 3] = self.centre + self.radius * np.array([c, 0.0, -s])
        return m

    def update(self, t: float) -> None:
        """Move the box to where it is at time t [s]."""
        self.mesh.transform = self._pose(t)
