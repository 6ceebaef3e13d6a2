"""Plain-numpy LPV, written for clarity: the oracle the GPU passes are tested against.

Volumes are arrays (n, n, n, 3, 4) indexed [x, y, z, rgb, sh] holding the SH coefficients
of radiant intensity [W/sr] per cell (lpv.sh for the basis).
"""

from .cascades import cascaded_irradiance, inflow_shell
from .geometry import blocking, geometry_grid, inject_geometry
from .glossy import glossy_radiance
from .inject import inject
from .lookup import irradiance, sample
from .placement import world_vertices
from .propagate import as_sent, carried_share, propagate, propagate_step
from .tonemap import tonemap

__all__ = [
    "as_sent",
    "carried_share",
    "blocking",
    "cascaded_irradiance",
    "inflow_shell",
    "geometry_grid",
    "glossy_radiance",
    "inject",
    "inject_geometry",
    "irradiance",
    "propagate",
    "propagate_step",
    "sample",
    "tonemap",
    "world_vertices",
]
