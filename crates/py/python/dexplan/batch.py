"""Batch planning for grasp datasets: plan (and optionally lift-test) many objects.

:func:`iter_batch` streams one :class:`ObjectResult` per object, in input order;
:func:`run_batch` runs a whole batch into a results folder (one Parquet table of
grasps, one ``dexplan.grasps/1`` JSON per object) and resumes it when run again.
Each object is one task: thesis ch. 2's ISF planner (:func:`dexplan.plan`, or
any ``method``), then the simulated lift test of its best valid grasps
(:func:`dexplan.lift_test`). Engines: ``"process"`` (a pool of local processes,
the default), ``"ray"`` (Ray tasks on a local or existing cluster) and
``"inline"`` (the calling process). Each object's seed is derived from the batch
seed and the object id, so the results are the same with any engine and worker
count. A failing object gives a result with ``error`` set; the others go on.
The process engine starts its workers with "spawn": a script that uses it needs
the usual ``if __name__ == "__main__":`` guard.
"""

from __future__ import annotations

import collections
import concurrent.futures as cf
import dataclasses
import inspect
import multiprocessing
import os
import re
import sys
from collections.abc import Iterable, Iterator, Mapping
from typing import Any, Callable, Optional, Union

import numpy as np

from dexplan import _batch_dataset as dataset
from dexplan._batch_dataset import GRASP_COLUMNS, OBJECT_COLUMNS
from dexplan._batch_worker import (
    BatchObject,
    ObjectResult,
    ObjectTask,
    Planner,
    Source,
    failed,
    limit_threads,
    method_name,
    object_seed,
    run_object,
)
from dexplan._dexplan import Hand, InvalidInputError, Mesh, PointCloud, lift_test

__all__ = [
    "GRASP_COLUMNS",
    "OBJECT_COLUMNS",
    "BatchObject",
    "BatchSummary",
    "ObjectResult",
    "iter_batch",
    "object_seed",
    "run_batch",
]

BACKENDS = ("process", "ray", "inline")
_ID = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+=-]{0,199}")
_DIED = "worker process died while planning this object (out of memory, or a crash)"

ObjectLike = Union[Source, BatchObject, tuple[Any, ...]]
"""An object of a batch: a :class:`BatchObject`, a source alone, ``(id, source)`` or ``(id, source, scale)``."""


def _as_object(item: Any, index: int) -> BatchObject:
    if isinstance(item, BatchObject):
        obj = item
    elif isinstance(item, tuple) and len(item) in (2, 3) and isinstance(item[0], str):
        obj = BatchObject(item[1], id=item[0], scale=item[2] if len(item) == 3 else 1.0)
    elif isinstance(item, (str, os.PathLike, PointCloud, Mesh, np.ndarray)):
        obj = BatchObject(item)
    else:
        raise InvalidInputError(
            f"object {index}: a path, PointCloud, Mesh, (N, 3) array, BatchObject or (id, source[, scale]); "
            f"got {type(item).__name__}"
        )
    if obj.id is None:
        default = os.path.splitext(os.path.basename(obj.path))[0] if obj.path else f"object-{index:06d}"
        obj = BatchObject(obj.source, id=default, scale=obj.scale, kind=obj.kind)
    if not (isinstance(obj.scale, (int, float)) and np.isfinite(obj.scale) and obj.scale > 0):
        raise InvalidInputError(f"object {obj.id!r}: scale must be a finite number > 0, got {obj.scale!r}")
    if obj.kind not in ("auto", "cloud", "mesh"):
        raise InvalidInputError(f"object {obj.id!r}: kind must be 'auto', 'cloud' or 'mesh', got {obj.kind!r}")
    return obj


def _objects(objects: Union[Iterable[ObjectLike], Mapping[str, Source]]) -> list[BatchObject]:
    if isinstance(objects, Mapping):
        items: list[Any] = [BatchObject(src, id=key) for key, src in objects.items()]
    else:
        items = list(objects)
    out = [_as_object(item, i) for i, item in enumerate(items)]
    seen: dict[str, int] = {}
    for i, obj in enumerate(out):
        assert obj.id is not None
        if not _ID.fullmatch(obj.id):
            raise InvalidInputError(
                f"object {i}: id {obj.id!r} is not a file name (letters, digits, _ . + = -, at most 200); "
                "give an id, e.g. BatchObject(path, id=...)"
            )
        if obj.id in seen:
            raise InvalidInputError(
                f"objects {seen[obj.id]} and {i} share the id {obj.id!r}; give each object its own id"
            )
        seen[obj.id] = i
    return out


def _tasks(
    objects: list[BatchObject],
    hand: Union[str, Hand],
    method: Planner,
    seed: int,
    quality: bool,
    lift: int,
    lift_settings: Optional[Mapping[str, Any]],
    mesh_points: int,
    threads: Optional[int],
    settings: dict[str, Any],
) -> list[ObjectTask]:
    if not (isinstance(method, str) or callable(method)):
        raise InvalidInputError(f"method: a method name of dexplan.plan or a callable, got {method!r}")
    if not isinstance(hand, Hand):
        Hand(hand)  # a bad hand fails the batch once, here, not every object
    if isinstance(lift, bool) or not isinstance(lift, int) or lift < 0:
        raise InvalidInputError(f"lift: how many of each object's best valid grasps to lift-test (>= 0), got {lift!r}")
    known = set(inspect.signature(lift_test).parameters) - {"hand", "grasp", "object", "q"}
    unknown = sorted(set(lift_settings or {}) - known)
    if unknown:
        raise InvalidInputError(f"lift_settings: unknown {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    if threads is not None and threads < 1:
        raise InvalidInputError(f"threads: at least 1 per object (or None), got {threads}")
    return [
        ObjectTask(
            index=i,
            object_id=str(obj.id),
            object=obj,
            seed=object_seed(seed, str(obj.id)),
            hand=hand,
            method=method,
            settings=dict(settings),
            quality=bool(quality),
            lift=lift,
            lift_settings=dict(lift_settings or {}),
            mesh_points=int(mesh_points),
            threads=threads,
        )
        for i, obj in enumerate(objects)
    ]


def _process_pool(workers: int, threads: Optional[int]) -> cf.ProcessPoolExecutor:
    # "spawn": a forked child would inherit the parent's thread pool without its threads.
    ctx = multiprocessing.get_context("spawn")
    return cf.ProcessPoolExecutor(workers, mp_context=ctx, initializer=limit_threads, initargs=(threads,))


def _isolated(task: ObjectTask) -> ObjectResult:
    """Runs one task alone in a fresh process: tells which object kills its worker."""
    with _process_pool(1, task.threads) as pool:
        try:
            return pool.submit(run_object, task).result()
        except cf.process.BrokenProcessPool:
            return failed(task, _DIED)


def _run_process(tasks: list[ObjectTask], workers: int, window: int) -> Iterator[ObjectResult]:
    todo = collections.deque(tasks)
    threads = tasks[0].threads if tasks else None
    pool = _process_pool(workers, threads)
    pending: collections.deque[tuple[ObjectTask, cf.Future[ObjectResult]]] = collections.deque()

    def fill() -> None:
        while todo and len(pending) < window:
            task = todo.popleft()
            pending.append((task, pool.submit(run_object, task)))

    try:
        fill()
        while pending:
            task, future = pending.popleft()
            try:
                result = future.result()
            except cf.process.BrokenProcessPool:
                # Some worker died; rerun each unfinished object alone to find the one that kills it.
                hit = [(task, future), *pending]
                pending.clear()
                pool.shutdown(cancel_futures=True)
                for t, f in hit:
                    done = f.done() and not f.cancelled() and f.exception() is None
                    yield f.result() if done else _isolated(t)
                pool = _process_pool(workers, threads)
                fill()
                continue
            yield result
            fill()
    finally:
        pool.shutdown(cancel_futures=True)


def _run_ray(tasks: list[ObjectTask], window: Optional[int], address: Optional[str]) -> Iterator[ObjectResult]:
    try:
        import ray
    except ImportError as err:
        raise ImportError("backend='ray' needs Ray: pip install 'dexplan[ray]'") from err
    if not ray.is_initialized():
        ray.init(address=address)
    if window is None:
        window = max(2, 2 * int(ray.cluster_resources().get("CPU", 1)))
    cpus = (tasks[0].threads or 1) if tasks else 1
    remote = ray.remote(num_cpus=cpus, max_retries=0)(run_object)
    todo = collections.deque(tasks)
    pending: collections.deque[tuple[ObjectTask, Any]] = collections.deque()

    def fill() -> None:
        while todo and len(pending) < window:
            task = todo.popleft()
            pending.append((task, remote.remote(task)))

    try:
        fill()
        while pending:
            task, ref = pending.popleft()
            try:
                result = ray.get(ref)
            except ray.exceptions.RayError as err:
                result = failed(task, f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}")
            yield result
            fill()
    finally:
        for _, ref in pending:
            try:
                ray.cancel(ref)
            except Exception:  # noqa: BLE001 - already finished or lost
                pass


def _run(
    tasks: list[ObjectTask],
    backend: str,
    workers: Optional[int],
    max_in_flight: Optional[int],
    ray_address: Optional[str],
) -> Iterator[ObjectResult]:
    if backend == "inline":
        return (run_object(dataclasses.replace(t, threads=None)) for t in tasks)
    if backend == "process":
        n = workers or os.cpu_count() or 1
        if n < 1:
            raise InvalidInputError(f"workers: at least 1, got {n}")
        return _run_process(tasks, n, max_in_flight or 2 * n)
    if backend == "ray":
        return _run_ray(tasks, max_in_flight, ray_address)
    raise InvalidInputError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")


def iter_batch(
    objects: Union[Iterable[ObjectLike], Mapping[str, Source]],
    hand: Union[str, Hand],
    *,
    method: Planner = "isf",
    seed: int = 0,
    quality: bool = False,
    lift: int = 0,
    lift_settings: Optional[Mapping[str, Any]] = None,
    backend: str = "process",
    workers: Optional[int] = None,
    threads: Optional[int] = 1,
    mesh_points: int = 3000,
    max_in_flight: Optional[int] = None,
    ray_address: Optional[str] = None,
    **settings: Any,
) -> Iterator[ObjectResult]:
    """Plans every object and yields one :class:`ObjectResult` per object, in input order, as
    soon as it and the objects before it are done.

    `objects`: paths, ``PointCloud``/``Mesh`` objects, (N, 3) arrays, :class:`BatchObject` or
    ``(id, source[, scale])`` tuples, or a mapping id -> source. Meshes are sampled to
    `mesh_points` surface points for planning and lift-tested as meshes. `method` is a method of
    :func:`dexplan.plan` or a planner callable; `settings` go to it (e.g. ``samples=20``).
    `quality` adds the ch. 6 metrics of each valid grasp; `lift` lift-tests that many best valid
    grasps per object (:func:`dexplan.lift_test` with `lift_settings`). `backend`: "process"
    (`workers` processes, default one per core), "ray" (Ray tasks; connects to `ray_address`,
    ``RAY_ADDRESS``, or starts a local Ray unless ``ray.init`` was called) or "inline".
    `threads` caps each worker's threads (default 1, so workers do not oversubscribe the cores).
    At most `max_in_flight` objects are queued at once (default: twice the workers or CPUs)."""
    objs = _objects(objects)
    tasks = _tasks(objs, hand, method, seed, quality, lift, lift_settings, mesh_points, threads, settings)
    return _run(tasks, backend, workers, max_in_flight, ray_address)


class BatchSummary:
    """What :func:`run_batch` did: the tables' paths, the ids it planned, skipped (complete in
    the folder) and the failures (id -> error)."""

    def __init__(self, root: str, planned: list[str], skipped: list[str], failed: dict[str, str]) -> None:
        self.out_dir = root
        self.grasps_path = os.path.join(root, "grasps.parquet")
        self.objects_path = os.path.join(root, "objects.parquet")
        self.planned = planned
        self.skipped = skipped
        self.failed = failed

    @property
    def ok(self) -> bool:
        return not self.failed

    def __repr__(self) -> str:
        return (
            f"BatchSummary(out_dir={self.out_dir!r}, planned={len(self.planned)}, skipped={len(self.skipped)}, "
            f"failed={len(self.failed)})"
        )


def _progress_line(k: int, n: int, result: Optional[ObjectResult], object_id: str) -> str:
    head = f"[{k}/{n}] {object_id}: "
    if result is None:
        return head + "complete in the folder, skipped"
    if not result.ok:
        return head + f"FAILED {result.error}"
    lifted = sum(1 for r in result.rows if r["lift_outcome"] is not None)
    lift = f", {result.held}/{lifted} held" if lifted else ""
    return head + f"{result.valid_grasps}/{len(result.rows)} valid{lift} ({result.seconds:.1f} s)"


def run_batch(
    objects: Union[Iterable[ObjectLike], Mapping[str, Source]],
    hand: Union[str, Hand],
    out_dir: Union[str, os.PathLike[str]],
    *,
    method: Planner = "isf",
    seed: int = 0,
    quality: bool = False,
    lift: int = 0,
    lift_settings: Optional[Mapping[str, Any]] = None,
    backend: str = "process",
    workers: Optional[int] = None,
    threads: Optional[int] = 1,
    mesh_points: int = 3000,
    max_in_flight: Optional[int] = None,
    ray_address: Optional[str] = None,
    resume: bool = True,
    progress: Union[bool, Callable[[str], None]] = False,
    **settings: Any,
) -> BatchSummary:
    """Runs :func:`iter_batch` (same arguments) and writes the dataset into `out_dir`:
    ``grasps.parquet`` (one row per grasp, columns :data:`GRASP_COLUMNS`), ``objects.parquet``
    (one row per object with its status and error, :data:`OBJECT_COLUMNS`) and
    ``grasps/<id>.json`` (``dexplan.grasps/1``). Needs pyarrow (``pip install 'dexplan[batch]'``).

    Run again on the same folder (`resume`, the default), objects whose results are complete
    there are skipped and failed or missing ones planned; the settings must be the same as the
    first run's (``batch.json``). With ``resume=False`` an existing batch folder is an error.
    `progress` prints one line per object to stderr (or passes it to a callable)."""
    objs = _objects(objects)
    tasks = _tasks(objs, hand, method, seed, quality, lift, lift_settings, mesh_points, threads, settings)
    manifest = {
        "hand": hand.name if isinstance(hand, Hand) else str(hand),
        "method": method_name(method),
        "seed": int(seed),
        "quality": bool(quality),
        "lift": lift,
        "lift_settings": dict(lift_settings or {}),
        "mesh_points": int(mesh_points),
        "settings": settings,
    }
    folder = dataset.ResultsFolder(out_dir, manifest, resume)
    say: Optional[Callable[[str], None]] = None
    if callable(progress):
        say = progress
    elif progress:
        say = lambda line: print(line, file=sys.stderr, flush=True)  # noqa: E731

    tables: list[Any] = [folder.load_done(t) for t in tasks]
    todo = [t for t, table in zip(tasks, tables) if table is None]
    errors: dict[int, str] = {}
    k = 0
    for t, table in zip(tasks, tables):
        if table is not None and say:
            k += 1
            say(_progress_line(k, len(tasks), None, t.object_id))
    for result in _run(todo, backend, workers, max_in_flight, ray_address):
        if result.ok:
            tables[result.index] = folder.store(result)
        else:
            errors[result.index] = str(result.error)
        k += 1
        if say:
            say(_progress_line(k, len(tasks), result, result.object_id))
    rows = [dataset.object_row(t, tables[t.index], errors.get(t.index)) for t in tasks]
    folder.write_tables([tb for tb in tables if tb is not None], rows)
    done_before = {t.index for t in tasks} - {t.index for t in todo}
    return BatchSummary(
        str(folder.root),
        planned=[t.object_id for t in todo if t.index not in errors],
        skipped=[t.object_id for t in tasks if t.index in done_before],
        failed={tasks[i].object_id: e for i, e in sorted(errors.items())},
    )
