"""The resumable store of a sweep: finished points on disk, merged into tables at the end.

Each finished Dask task (one chunk of points) becomes one small JSON file
``OUT/points/<hash>.json`` holding its rows, written atomically (temporary file and
rename, :func:`vsa_embody.app.io.write_json`) as soon as it arrives, so an
interrupt or a killed process loses no finished point and leaves no half-written
file.  A point is finished when a row with its key is stored; a rerun skips it.

:func:`write_tables` merges the stored rows of the current grid, in grid order,
into ``results.parquet`` (with each column's unit and description in its field
metadata) and ``results.csv``; points not yet finished appear with status
``pending``.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from ...errors import VsaError
from ..io import atomic_path, write_json
from .evaluate import COLUMNS, TEXT_COLUMNS, empty_row
from .spec import SweepSpec

#: Statuses that are final results (stored, not repeated by a rerun).
FINAL = ("ok", "infeasible", "invalid")


class SweepStore:
    """The folder ``out`` of one sweep: ``points/`` (finished chunks) and the tables."""

    def __init__(self, out: str | Path) -> None:
        self.out = Path(out)
        self.points_dir = self.out / "points"

    def finished(self) -> dict[str, dict]:
        """Rows of every stored point by key (files that fail to parse are reported)."""
        rows: dict[str, dict] = {}
        if not self.points_dir.is_dir():
            return rows
        for f in sorted(self.points_dir.glob("*.json")):  # temporaries start with '.'
            try:
                chunk = json.loads(f.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise VsaError(f"unreadable sweep result {f}: {exc}; delete it to recompute "
                              f"its points") from None
            for row in chunk:
                if row.get("status") in FINAL:
                    rows.setdefault(row["key"], row)
        return rows

    def save(self, rows: list[dict]) -> Path | None:
        """Store the final rows of one finished task atomically; returns the file."""
        final = [r for r in rows if r.get("status") in FINAL]
        if not final:
            return None
        name = hashlib.sha256("".join(r["key"] for r in final).encode()).hexdigest()[:20]
        return write_json(self.points_dir / f"{name}.json", final)

    def table(self, spec: SweepSpec, rows: dict[str, dict] | None = None) -> pa.Table:
        """The grid's rows in grid order (pending points included) as an Arrow table."""
        rows = self.finished() if rows is None else rows
        records = []
        for p in spec.points():
            base = empty_row({"index": p.index, "key": p.key, "values": p.values})
            stored = rows.get(p.key)
            if stored is None:
                base["status"] = "pending"
            else:
                base.update({k: stored.get(k, base[k]) for k in COLUMNS})
            records.append({k: (math.nan if v is None else v) for k, v in base.items()})
        fields = [pa.field("index", pa.int64(), metadata={"description": "grid position"}),
                  pa.field("key", pa.string(), metadata={"description": "point hash"})]
        fields += [pa.field(a.name, pa.float64(), metadata={"description": "axis"})
                   for a in spec.axes]
        for name, (unit, text) in COLUMNS.items():
            kind = pa.string() if name in TEXT_COLUMNS else pa.float64()
            fields.append(pa.field(name, kind, metadata={"unit": unit, "description": text}))
        schema = pa.schema(fields)
        return pa.Table.from_pylist(records, schema=schema)

    def write_tables(self, spec: SweepSpec, rows: dict[str, dict] | None = None
                     ) -> tuple[Path, Path, pa.Table]:
        """Write ``results.parquet`` and ``results.csv`` atomically; returns both and the
        table."""
        table = self.table(spec, rows)
        parquet, csv = self.out / "results.parquet", self.out / "results.csv"
        with atomic_path(parquet) as tmp:
            pq.write_table(table, tmp)
        with atomic_path(csv) as tmp:
            pacsv.write_csv(table, tmp)
        return parquet, csv, table


__all__ = ["FINAL", "SweepStore"]
