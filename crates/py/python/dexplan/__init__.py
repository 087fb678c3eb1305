"""dexplan: grasp planning on point clouds for grippers and multi-fingered hands.

Clouds and meshes go in and out as numpy ``(N, 3)`` float64 arrays. Every error
dexplan raises is a subclass of :class:`DexplanError`.
"""

from dexplan._dexplan import (
    DexplanError,
    FileError,
    InternalError,
    InvalidInputError,
    Mesh,
    ModelError,
    ParseError,
    PointCloud,
    UnsupportedFormatError,
    __version__,
)

__all__ = [
    "DexplanError",
    "FileError",
    "InternalError",
    "InvalidInputError",
    "Mesh",
    "ModelError",
    "ParseError",
    "PointCloud",
    "UnsupportedFormatError",
    "__version__",
]
