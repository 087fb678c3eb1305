"""dexplan: grasp planning on point clouds for grippers and multi-fingered hands.

Clouds and meshes go in and out as numpy ``(N, 3)`` float64 arrays (other
numeric dtypes are cast safely; NaN, wrong shapes and unsafe casts raise
:class:`InvalidInputError`). Every error dexplan raises is a subclass of
:class:`DexplanError`. Long calls release the GIL, and result objects pickle.
"""

from dexplan._dexplan import (
    DexplanError,
    FileError,
    Hand,
    InternalError,
    InvalidInputError,
    Mesh,
    ModelError,
    ParseError,
    PointCloud,
    UnsupportedFormatError,
    dbscan,
    estimate_normals,
    grasp_quality,
    hand_names,
    kmeans,
    make_object,
    object_names,
    read_cloud,
    read_mesh,
    remove_outliers,
    scan,
    segment_plane,
    voxel_downsample,
    write_cloud,
    write_mesh,
    __version__,
)

__all__ = [
    "DexplanError",
    "FileError",
    "Hand",
    "InternalError",
    "InvalidInputError",
    "Mesh",
    "ModelError",
    "ParseError",
    "PointCloud",
    "UnsupportedFormatError",
    "dbscan",
    "estimate_normals",
    "grasp_quality",
    "hand_names",
    "kmeans",
    "make_object",
    "object_names",
    "read_cloud",
    "read_mesh",
    "remove_outliers",
    "scan",
    "segment_plane",
    "voxel_downsample",
    "write_cloud",
    "write_mesh",
    "__version__",
]
