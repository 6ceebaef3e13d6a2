"""Fly camera: position, yaw and pitch, moved by keys and mouse; gives an lpv Camera."""

from __future__ import annotations

import math

import numpy as np

from ..scene.model import Camera

UP = np.array([0.0, 1.0, 0.0])
MAX_PITCH = 89.0  # degrees: looking straight up or down has no defined yaw


class FlyCamera:
    def __init__(self, start: Camera, speed: float):
        self.start = start
        self.speed = speed  # metres per second at speed factor 1
        self.reset()

    def reset(self):
        self.position = np.array(self.start.position, np.float64)
        f = self.start.forward
        self.yaw = math.degrees(math.atan2(f[0], -f[2]))  # 0: looking down -z
        self.pitch = math.degrees(math.asin(float(np.clip(f[1], -1.0, 1.0))))
        self.fov = self.start.fov

    @property
    def forward(self) -> np.ndarray:
        y, p = math.radians(self.yaw), math.radians(self.pitch)
        return np.array([math.sin(y) * math.cos(p), math.sin(p), -math.cos(y) * math.cos(p)])

    def look(self, dx: float, dy: float, degrees_per_pixel: float = 0.2):
        self.yaw += dx * degrees_per_pixel
        self.pitch = float(np.clip(self.pitch - dy * degrees_per_pixel, -MAX_PITCH, MAX_PITCH))

    def move(self, dt: float, forward: float, right: float, up: float, factor: float = 1.0):
        """Move along the view direction, its horizontal right and world up; each of
        forward/right/up is -1, 0 or 1 (keys held), `factor` scales the speed."""
        f = self.forward
        r = np.cross(f, UP)
        r /= max(np.linalg.norm(r), 1e-9)
        step = self.speed * factor * dt
        self.position = self.position + step * (forward * f + right * r + up * UP)

    def orbit(self, degrees: float, centre):
        """Turn the camera about the vertical axis through `centre`, keeping its view of it."""
        c = np.asarray(centre, np.float64)
        a = math.radians(degrees)
        d = self.position - c
        x, z = d[0] * math.cos(a) + d[2] * math.sin(a), -d[0] * math.sin(a) + d[2] * math.cos(a)
        self.position = c + np.array([x, d[1], z])
        self.yaw -= degrees

    def camera(self) -> Camera:
        return Camera(self.position, self.position + self.forward, UP, self.fov)
