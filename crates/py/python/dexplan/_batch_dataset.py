"""The results folder of :func:`dexplan.batch.run_batch`: Parquet tables, per-object files, resume.

Layout (every file is written to a temporary name and renamed, so a file that
exists is complete)::

    batch.json            the batch's settings ("schema": "dexplan.batch/1"); resuming checks them
    grasps/<id>.json      each object's dexplan.grasps/1 document
    rows/<id>.parquet     each object's rows of the grasp table; its presence marks the object done
    grasps.parquet        every object's rows, in input order
    objects.parquet       one row per object: status, error, counts
"""

from __future__ import annotations

import importlib
import json
import os
import pathlib
from typing import Any, Callable, Optional

from dexplan._batch_worker import ObjectResult, ObjectTask
from dexplan._dexplan import FileError, InvalidInputError

MANIFEST_SCHEMA = "dexplan.batch/1"
ROW_META_KEY = b"dexplan.batch.object"

GRASP_COLUMNS = (
    "object_id", "object_path", "object_scale", "hand", "method", "grasp_index",
    "position", "quaternion_xyzw", "joint_values", "width", "fitting_error", "collision", "valid",
    "width_feasible", "quality_contacts", "ferrari_canny_l1", "wrench_volume", "force_closure",
    "force_closure_exact", "q_vol", "grasp_isotropy", "q_gsp", "lift_outcome", "lift_held",
    "lift_slip_distance", "lift_object_rise", "lift_peak_contact_force", "lift_peak_total_force",
)  # fmt: skip
"""Columns of ``grasps.parquet`` (one row per grasp), in order."""

OBJECT_COLUMNS = (
    "object_id", "object_path", "object_scale", "seed", "status", "error", "grasps", "valid_grasps",
    "lift_tested", "lift_held",
)  # fmt: skip
"""Columns of ``objects.parquet`` (one row per object), in order."""


def require_pyarrow() -> Any:
    """The `pyarrow` module (imported on first use: planning without a dataset does not need it)."""
    try:
        importlib.import_module("pyarrow.parquet")
    except ImportError as err:
        raise ImportError("dexplan.batch writes Parquet with pyarrow: pip install 'dexplan[batch]'") from err
    return importlib.import_module("pyarrow")


def _parquet() -> Any:
    require_pyarrow()
    return importlib.import_module("pyarrow.parquet")


def grasp_schema() -> Any:
    pa = require_pyarrow()
    f64, b, s, i32 = pa.float64(), pa.bool_(), pa.string(), pa.int32()
    types = {
        "object_id": s, "object_path": s, "object_scale": f64, "hand": s, "method": s, "grasp_index": i32,
        "position": pa.list_(f64, 3), "quaternion_xyzw": pa.list_(f64, 4), "joint_values": pa.list_(f64),
        "width": f64, "fitting_error": f64, "collision": b, "valid": b, "width_feasible": b,
        "quality_contacts": i32, "ferrari_canny_l1": f64, "wrench_volume": f64, "force_closure": b,
        "force_closure_exact": b, "q_vol": f64, "grasp_isotropy": f64, "q_gsp": f64,
        "lift_outcome": s, "lift_held": b, "lift_slip_distance": f64, "lift_object_rise": f64,
        "lift_peak_contact_force": f64, "lift_peak_total_force": f64,
    }  # fmt: skip
    return pa.schema([(c, types[c]) for c in GRASP_COLUMNS])


def object_schema() -> Any:
    pa = require_pyarrow()
    types = {
        "object_id": pa.string(), "object_path": pa.string(), "object_scale": pa.float64(),
        "seed": pa.uint64(), "status": pa.string(), "error": pa.string(), "grasps": pa.int32(),
        "valid_grasps": pa.int32(), "lift_tested": pa.int32(), "lift_held": pa.int32(),
    }  # fmt: skip
    return pa.schema([(c, types[c]) for c in OBJECT_COLUMNS])


def rows_table(rows: list[dict[str, Any]]) -> Any:
    pa = require_pyarrow()
    return pa.Table.from_pylist(rows, schema=grasp_schema())


def _identity(result: ObjectResult) -> dict[str, Any]:
    return {"id": result.object_id, "path": result.object_path, "scale": result.object_scale, "seed": result.seed}


def _task_identity(task: ObjectTask) -> dict[str, Any]:
    obj = task.object
    return {"id": task.object_id, "path": obj.path, "scale": float(obj.scale), "seed": task.seed}


def _plain(value: Any) -> Any:
    """numpy scalars and arrays (and anything else) in batch.json."""
    return value.tolist() if hasattr(value, "tolist") else str(value)


def _atomic(path: pathlib.Path, write: Callable[[pathlib.Path], None]) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path: pathlib.Path, text: str) -> None:
    def write(tmp: pathlib.Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    _atomic(path, write)


def write_parquet(path: pathlib.Path, table: Any) -> None:
    pq = _parquet()
    _atomic(path, lambda tmp: pq.write_table(table, tmp))


class ResultsFolder:
    """A batch's results folder: checks or writes ``batch.json``, tells which objects are done,
    stores each finished object and writes the two tables."""

    def __init__(self, root: os.PathLike[str] | str, manifest: dict[str, Any], resume: bool) -> None:
        require_pyarrow()
        self.root = pathlib.Path(root)
        plain = json.dumps({"schema": MANIFEST_SCHEMA, **manifest}, default=_plain)
        self.manifest = json.loads(plain)
        path = self.root / "batch.json"
        if self.root.exists() and not self.root.is_dir():
            raise FileError(f"{self.root}: exists and is not a folder")
        if path.exists():
            if not resume:
                raise FileError(f"{self.root}: already holds a batch; resume it or choose a new folder")
            try:
                old = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError) as err:
                raise FileError(f"{path}: unreadable ({err}); choose a new folder") from err
            changed = sorted(k for k in set(old) | set(self.manifest) if old.get(k) != self.manifest.get(k))
            if changed:
                raise InvalidInputError(
                    f"{self.root}: holds a batch with other {', '.join(changed)}; resume with the same "
                    "settings or choose a new folder"
                )
        (self.root / "grasps").mkdir(parents=True, exist_ok=True)
        (self.root / "rows").mkdir(exist_ok=True)
        if not path.exists():
            write_text(path, json.dumps(self.manifest, indent=2))

    def _rows_path(self, object_id: str) -> pathlib.Path:
        return self.root / "rows" / f"{object_id}.parquet"

    def _json_path(self, object_id: str) -> pathlib.Path:
        return self.root / "grasps" / f"{object_id}.json"

    def load_done(self, task: ObjectTask) -> Optional[Any]:
        """The stored rows of `task`'s object when its results are complete and were made from the
        same source, scale and seed; else ``None`` (the object is planned again)."""
        pq = _parquet()
        rows, doc = self._rows_path(task.object_id), self._json_path(task.object_id)
        if not (rows.is_file() and doc.is_file()):
            return None
        try:
            table = pq.read_table(rows)
            meta = json.loads((table.schema.metadata or {}).get(ROW_META_KEY, b"null"))
            json.loads(doc.read_text(encoding="utf-8"))
        except Exception:  # noqa: BLE001 - any unreadable file means "not done"
            return None
        if meta != _task_identity(task) or table.schema.remove_metadata() != grasp_schema():
            return None
        return table.replace_schema_metadata(None)

    def store(self, result: ObjectResult) -> Any:
        """Writes a finished object's JSON, then its rows (the completion mark); returns the rows."""
        assert result.ok and result.grasps_json is not None
        write_text(self._json_path(result.object_id), result.grasps_json)
        table = rows_table(result.rows)
        meta = {ROW_META_KEY: json.dumps(_identity(result)).encode()}
        write_parquet(self._rows_path(result.object_id), table.replace_schema_metadata(meta))
        return table

    def write_tables(self, tables: list[Any], objects: list[dict[str, Any]]) -> None:
        pa = require_pyarrow()
        grasps = pa.concat_tables(tables) if tables else grasp_schema().empty_table()
        write_parquet(self.root / "grasps.parquet", grasps)
        write_parquet(self.root / "objects.parquet", pa.Table.from_pylist(objects, schema=object_schema()))


def object_row(task: ObjectTask, table: Optional[Any], error: Optional[str]) -> dict[str, Any]:
    """The `objects.parquet` row of an object from its grasp rows (or its error)."""
    obj = task.object
    row: dict[str, Any] = {"object_id": task.object_id, "object_path": obj.path, "object_scale": float(obj.scale)}
    row.update(seed=task.seed, status="failed" if error else "ok", error=error)
    if table is None:
        return {**row, "grasps": 0, "valid_grasps": 0, "lift_tested": 0, "lift_held": 0}
    cols = table.select(["valid", "lift_outcome", "lift_held"]).to_pydict()
    row["grasps"] = table.num_rows
    row["valid_grasps"] = sum(1 for v in cols["valid"] if v)
    row["lift_tested"] = sum(1 for v in cols["lift_outcome"] if v is not None)
    row["lift_held"] = sum(1 for v in cols["lift_held"] if v)
    return row
