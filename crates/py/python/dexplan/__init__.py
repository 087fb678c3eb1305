"""dexplan: grasp planning on point clouds for grippers and multi-fingered hands.

Clouds and meshes go in and out as numpy ``(N, 3)`` float64 arrays (other
numeric dtypes are cast safely; NaN, wrong shapes and unsafe casts raise
:class:`InvalidInputError`). Every error dexplan raises is a subclass of
:class:`DexplanError`. Long calls release the GIL, and result objects pickle.
"""

from dexplan._dexplan import (
    DexplanError,
    FileError,
    Grasp,
    Hand,
    InternalError,
    InvalidInputError,
    LiftResult,
    Mesh,
    ModelError,
    ParseError,
    PlanResult,
    PointCloud,
    UnsupportedFormatError,
    centre_of_mass,
    dbscan,
    estimate_normals,
    evaluate_grasps,
    grasp_quality,
    hand_names,
    kmeans,
    lift_test,
    make_object,
    object_names,
    plan,
    rank_grasps,
    read_cloud,
    read_mesh,
    register,
    remove_outliers,
    scan,
    segment_plane,
    split,
    trajectory,
    voxel_downsample,
    write_cloud,
    write_mesh,
    view_html,
    __version__,
)
from dexplan import batch
from dexplan import lti, manip, nn
from dexplan import assembly

__all__ = [
    "DexplanError",
    "FileError",
    "Grasp",
    "Hand",
    "InternalError",
    "InvalidInputError",
    "LiftResult",
    "Mesh",
    "ModelError",
    "ParseError",
    "PlanResult",
    "PointCloud",
    "UnsupportedFormatError",
    "centre_of_mass",
    "dbscan",
    "estimate_normals",
    "evaluate_grasps",
    "grasp_quality",
    "hand_names",
    "kmeans",
    "lift_test",
    "make_object",
    "object_names",
    "plan",
    "random_object",
    "rank_grasps",
    "read_cloud",
    "read_mesh",
    "register",
    "remove_outliers",
    "scan",
    "segment_plane",
    "split",
    "trajectory",
    "voxel_downsample",
    "write_cloud",
    "write_mesh",
    "view_html",
    "__version__",
    "batch",
    "lti",
    "manip",
    "nn",
    "assembly",
]


def random_object(seed: int, size: float = 0.0, resolution: int = 40) -> Mesh:
    """The seeded irregular object ``seed`` (``make_object("random", seed=...)``).

    Its family is ``seed % 7`` (blob, union, blend, thin, flat, long, hollow); ``size`` is the
    longest side in metres (0: the drawn 2-15 cm); the mesh is closed and outward-wound.
    """
    return make_object("random", seed=seed, size=size, resolution=resolution)
