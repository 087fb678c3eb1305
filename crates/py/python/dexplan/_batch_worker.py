"""The per-object work of :mod:`dexplan.batch`, run in worker processes (or Ray tasks).

One task loads one object, plans grasps on it (thesis ch. 2's ISF through
:func:`dexplan.plan`, or any method given), optionally lift-tests its best valid
grasps in the simulator, and returns an :class:`ObjectResult`: the object's
``dexplan.grasps/1`` document and its rows of the grasp table. Every error is
caught and returned as the object's ``error``, so one bad object never stops a
batch. Workers never touch the results folder: the driver writes every file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import pathlib
import time
from typing import Any, Callable, Optional, Union

import numpy as np

from dexplan._dexplan import (
    Hand,
    LiftResult,
    Mesh,
    PlanResult,
    PointCloud,
    lift_test,
    plan,
    read_cloud,
    read_mesh,
)

Source = Union[str, "os.PathLike[str]", PointCloud, Mesh, np.ndarray]
"""What an object can be: a file path, a cloud, a mesh or an (N, 3) array of points."""

Planner = Union[str, Callable[..., Any]]
"""A method name of :func:`dexplan.plan` (``"isf"``), or a callable
``planner(cloud, hand, *, seed, quality, **settings)`` returning a result with
``to_dict()`` (a ``dexplan.grasps/1`` dict) and ``grasps`` (objects with ``valid``)."""

MESH_SUFFIXES = (".obj", ".stl")
SEED_MASK = (1 << 63) - 1

QUALITY_COLUMNS = {
    "contacts": "quality_contacts",
    "epsilon": "ferrari_canny_l1",
    "volume": "wrench_volume",
    "force_closure": "force_closure",
    "force_closure_exact": "force_closure_exact",
    "q_vol": "q_vol",
    "isotropy": "grasp_isotropy",
    "q_gsp": "q_gsp",
}
"""Quality entry of a ``dexplan.grasps/1`` grasp -> column of the grasp table (Dex-Net's names where it has one)."""

LIFT_COLUMNS = ("lift_outcome", "lift_held", "lift_slip_distance", "lift_object_rise",
                "lift_peak_contact_force", "lift_peak_total_force")


def object_seed(seed: int, object_id: str) -> int:
    """The planning seed of one object: a hash of the batch seed and the object id (not its
    position in the list), so an object gets the same grasps in any batch, order, backend or
    worker count."""
    digest = hashlib.sha256(f"dexplan.batch/1:{int(seed)}:{object_id}".encode()).digest()
    return int.from_bytes(digest[:8], "little") & SEED_MASK


def method_name(method: Planner) -> str:
    if isinstance(method, str):
        return method
    return f"{getattr(method, '__module__', '?')}.{getattr(method, '__qualname__', repr(method))}"


@dataclasses.dataclass(frozen=True)
class BatchObject:
    """One object of a batch: ``source`` (a path, ``PointCloud``, ``Mesh`` or (N, 3) array), its
    ``id`` (default: the file stem, or ``object-<index>``), a uniform ``scale`` applied on loading
    (e.g. 0.001 for a mesh in millimetres) and ``kind`` of a file ("auto": .obj/.stl and PLY files
    with faces are meshes, other files clouds; "cloud"; "mesh")."""

    source: Source
    id: Optional[str] = None
    scale: float = 1.0
    kind: str = "auto"

    @property
    def path(self) -> Optional[str]:
        """The source as a string when it is a file, else ``None``."""
        if isinstance(self.source, (str, os.PathLike)):
            return os.fspath(self.source)
        return None


@dataclasses.dataclass(frozen=True)
class ObjectTask:
    """Everything a worker needs for one object (picklable)."""

    index: int
    object_id: str
    object: BatchObject
    seed: int
    hand: Union[str, Hand]
    method: Planner
    settings: dict[str, Any]
    quality: bool
    lift: int
    lift_settings: dict[str, Any]
    mesh_points: int
    threads: Optional[int]


@dataclasses.dataclass
class ObjectResult:
    """What a batch returns for one object, in input order.

    ``error`` is ``None`` on success, else ``"<ExceptionType>: <message>"``. ``grasps_json`` is the
    object's ``dexplan.grasps/1`` document (its ``object`` is the file path, or the id), ``rows``
    its rows of the grasp table (plain values, the columns of :data:`dexplan.batch.GRASP_COLUMNS`).
    ``plan`` and ``lifts`` (grasp index -> ``LiftResult``) are the native results; ``seconds`` the
    worker's wall time. Two results compare equal when everything but ``plan``, ``lifts`` and
    ``seconds`` is equal."""

    index: int
    object_id: str
    object_path: Optional[str]
    object_scale: float
    seed: int
    error: Optional[str] = None
    grasps_json: Optional[str] = None
    rows: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    plan: Optional[PlanResult] = dataclasses.field(default=None, compare=False, repr=False)
    lifts: dict[int, LiftResult] = dataclasses.field(default_factory=dict, compare=False, repr=False)
    seconds: float = dataclasses.field(default=0.0, compare=False)

    @property
    def ok(self) -> bool:
        return self.error is None

    @property
    def valid_grasps(self) -> int:
        return sum(1 for r in self.rows if r["valid"])

    @property
    def held(self) -> int:
        return sum(1 for r in self.rows if r["lift_held"])


def limit_threads(threads: Optional[int]) -> None:
    """Caps dexplan's thread pool in this (worker) process; effective before its first parallel call."""
    if threads is not None:
        os.environ["RAYON_NUM_THREADS"] = str(int(threads))


def _ply_has_faces(path: pathlib.Path) -> bool:
    try:
        with open(path, "rb") as f:
            header = f.read(4096).split(b"end_header", 1)[0]
    except OSError:
        return False
    for line in header.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[:2] == [b"element", b"face"]:
            return parts[2] != b"0"
    return False


def _scaled_cloud(cloud: PointCloud, scale: float) -> PointCloud:
    return cloud if scale == 1.0 else PointCloud(cloud.points * scale, cloud.normals)


def load_object(obj: BatchObject) -> Union[PointCloud, Mesh]:
    """The object as a cloud or mesh, scaled (raises the reader's ``DexplanError`` on a bad file)."""
    src = obj.source
    if isinstance(src, (str, os.PathLike)):
        path = pathlib.Path(src)
        kind = obj.kind
        if kind == "auto":
            suffix = path.suffix.lower()
            is_mesh = suffix in MESH_SUFFIXES or (suffix == ".ply" and _ply_has_faces(path))
            kind = "mesh" if is_mesh else "cloud"
        src = read_mesh(path) if kind == "mesh" else read_cloud(path)
    elif not isinstance(src, (PointCloud, Mesh)):
        src = PointCloud(np.asarray(src))
    if isinstance(src, Mesh):
        return src if obj.scale == 1.0 else Mesh(src.vertices * obj.scale, src.triangles)
    return _scaled_cloud(src, obj.scale)


def _quality_values(record: dict[str, Any]) -> dict[str, Any]:
    quality = record.get("quality") or {}
    return {column: quality.get(key) for key, column in QUALITY_COLUMNS.items()}


def _lift_values(lift: Optional[LiftResult]) -> dict[str, Any]:
    if lift is None:
        return dict.fromkeys(LIFT_COLUMNS)
    return {
        "lift_outcome": lift.outcome,
        "lift_held": lift.held,
        "lift_slip_distance": lift.slip_distance,
        "lift_object_rise": lift.object_rise,
        "lift_peak_contact_force": lift.peak_contact_force,
        "lift_peak_total_force": lift.peak_total_force,
    }


def _plan(task: ObjectTask, cloud: PointCloud, hand: Hand) -> Any:
    if isinstance(task.method, str):
        return plan(cloud, hand, method=task.method, quality=task.quality, seed=task.seed, **task.settings)
    return task.method(cloud, hand, seed=task.seed, quality=task.quality, **task.settings)


def _solve(task: ObjectTask, result: ObjectResult, stage: list[str]) -> None:
    obj = task.object
    stage[0] = "loading the hand"
    hand = task.hand if isinstance(task.hand, Hand) else Hand(task.hand)
    stage[0] = "loading the object"
    shape = load_object(obj)
    cloud = shape.sample(task.mesh_points, seed=task.seed) if isinstance(shape, Mesh) else shape
    stage[0] = "planning"
    planned = _plan(task, cloud, hand)
    doc = planned.to_dict()
    doc["object"] = obj.path if obj.path is not None else task.object_id
    grasps = list(planned.grasps)
    lifted = [i for i, g in enumerate(grasps) if g.valid][: task.lift]
    lifts = {}
    for i in lifted:
        stage[0] = f"lift-testing grasp {i}"
        lifts[i] = lift_test(hand, grasps[i], shape, **task.lift_settings)
    stage[0] = "collecting the results"
    name = method_name(task.method)
    for i, (g, record) in enumerate(zip(grasps, doc["grasps"])):
        row = {
            "object_id": task.object_id,
            "object_path": obj.path,
            "object_scale": float(obj.scale),
            "hand": hand.name,
            "method": name,
            "grasp_index": i,
            "position": list(record["palm"]["translation"]),
            "quaternion_xyzw": list(record["palm"]["quaternion"]),
            "joint_values": list(record["q"]),
            "width": record["width"],
            "fitting_error": record["fitting_error"],
            "collision": record["collision"],
            "valid": bool(g.valid),
            "width_feasible": record["width_feasible"],
        }
        row.update(_quality_values(record))
        row.update(_lift_values(lifts.get(i)))
        result.rows.append(row)
    result.grasps_json = json.dumps(doc, indent=2)
    result.plan = planned if isinstance(planned, PlanResult) else None
    result.lifts = lifts


def run_object(task: ObjectTask) -> ObjectResult:
    """Plans (and lift-tests) one object; never raises for a problem of the object itself."""
    limit_threads(task.threads)
    obj = task.object
    result = ObjectResult(task.index, task.object_id, obj.path, float(obj.scale), task.seed)
    t0 = time.perf_counter()
    stage = ["starting"]
    try:
        _solve(task, result, stage)
    except Exception as err:  # one bad object must not stop the batch
        result.error = f"{type(err).__name__} while {stage[0]}: {err}"
        result.rows, result.grasps_json, result.plan, result.lifts = [], None, None, {}
    result.seconds = time.perf_counter() - t0
    return result


def failed(task: ObjectTask, error: str) -> ObjectResult:
    """The result of an object whose worker died or was lost."""
    obj = task.object
    return ObjectResult(task.index, task.object_id, obj.path, float(obj.scale), task.seed, error=error)
