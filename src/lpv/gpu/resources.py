"""The renderer's GL resources that depend on the settings (passes sized to the image, light
volumes sized to the grid, ...): each made on first use and made again when its key, the
settings it depends on, changes."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, TypeVar

import moderngl

from ..errors import InputError

if TYPE_CHECKING:
    from ..gi.gathering import GatheredVolumes
    from ..gi.propagation import PropagationVolumes
    from .passes.direct import DirectPass
    from .passes.gbuffer import GBufferPass
    from .passes.rsm import RSMPass
    from .passes.shade import ShadePass
    from .passes.shadow import ShadowPass
    from .passes.tonemap import TonemapPass
    from .volume import VolumeTextures

T = TypeVar("T")


class Resources:
    """Resources by kind (a short name: "gbuffer", "volumes", ...), one object each. The
    properties name those that callers read after a frame (None before the first that
    made them); get() makes them. `parking` is a framebuffer bound while a resource is
    released: moderngl re-binds the framebuffer bound last, which must not be one just
    deleted."""

    def __init__(self, parking: moderngl.Framebuffer):
        self._parking = parking
        self._made: dict[str, tuple[object, object]] = {}  # kind -> (key, object)

    def get(self, kind: str, key, make: Callable[[], T]) -> T:
        """The resource `kind`, made by make() on first use and again (the old one released)
        when `key` changes. A driver's refusal is an InputError naming the kind: limits.py's
        estimate let through what the driver could not allocate."""
        old = self._made.get(kind)
        if old is not None and old[0] == key:
            return old[1]
        if old is not None:
            self._parking.use()
            old[1].release()
            del self._made[kind]
        try:
            made = make()
        except moderngl.Error as exc:
            detail = str(exc).strip().splitlines()[0] if str(exc).strip() else "no reason given"
            raise InputError(
                f"the OpenGL driver could not allocate the {kind} resources for "
                f"these settings ({detail}): try a smaller size or grid"
            ) from None
        self._made[kind] = (key, made)
        return made

    def find(self, kind: str):
        """The resource `kind` as made last, or None."""
        made = self._made.get(kind)
        return made[1] if made is not None else None

    def __contains__(self, kind: str) -> bool:
        return kind in self._made

    def forget(self) -> None:
        """Drop every resource without releasing it (the context's release_all frees them)."""
        self._made.clear()

    # The camera's and the lights' passes (Renderer), the final pass (gi.GIMethod.shade).
    @property
    def gbuffer(self) -> GBufferPass | None:
        return self.find("gbuffer")

    @property
    def shadow(self) -> ShadowPass | None:
        return self.find("shadow")

    @property
    def rsm(self) -> RSMPass | None:
        return self.find("rsm")

    @property
    def direct(self) -> DirectPass | None:
        return self.find("direct")

    @property
    def tonemap(self) -> TonemapPass | None:
        return self.find("tonemap")

    @property
    def brdf_table(self) -> moderngl.Texture | None:
        """The glossy materials' BRDF table (made for scenes with a glossy material)."""
        return self.find("brdf_table")

    @property
    def shade(self) -> ShadePass | None:
        return self.find("shade")

    # The GI methods' (gi/*.py).
    @property
    def propagation_volumes(self) -> PropagationVolumes | None:
        """--gi lpv's light volumes."""
        return self.find("volumes")

    @property
    def gathered_volumes(self) -> GatheredVolumes | None:
        """--gi gathered's light volumes."""
        return self.find("gathered_volumes")

    @property
    def glossy_early(self) -> VolumeTextures | None:
        """The propagation's earlier accumulation for the glossy march."""
        return self.find("glossy_early")

    @property
    def geometry(self) -> list | None:
        """A geometry volume per cascade (gi.base.PassList of GeometryPass)."""
        return self.find("geometry")
