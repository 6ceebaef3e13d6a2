"""lpv: real-time global illumination by light propagation volumes.

import lpv
scene = lpv.load_scene("cornell")
frame = lpv.Renderer(lpv.Settings(width=256, height=256)).render(scene)
frame.aovs["indirect"]  # (256, 256, 3) float32, linear radiance
"""

from .errors import GLContextError, InputError
from .renderer import AOVS, Frame, Renderer
from .scene import (
    Camera,
    DirectionalLight,
    Material,
    Mesh,
    PointLight,
    Scene,
    SpotLight,
    load_scene,
)
from .settings import Settings

__all__ = [
    "AOVS",
    "Camera",
    "DirectionalLight",
    "Frame",
    "GLContextError",
    "InputError",
    "Material",
    "Mesh",
    "PointLight",
    "Renderer",
    "Scene",
    "Settings",
    "SpotLight",
    "load_scene",
]
__version__ = "0.1.0"
