"""A study's table: one row per case, as CSV or Parquet by the file's suffix, kept as cases complete.

Columns: ``case`` (its index in the study), ``case_id`` (:func:`aselin.study.cases.case_id`),
the varied keys, the quantities (empty / null where the model has none), ``status`` ("ok" or
the one-line error) and ``elapsed_s``. What the study is (design, hinge, grids, random keys,
seed, quantities, aselin's version, the clearance speed) is kept with it: the CSV's first line,
``# aselin study {json}``, and the Parquet file's schema metadata (key ``aselin_study``).

A CSV grows by whole lines, flushed as each case completes; a Parquet file is rewritten through
a temporary sibling and a rename at each case. Either way a killed study leaves every completed
case in the file. A file aselin did not write, or that holds another study, is never touched.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from aselin.errors import InputError
from aselin.outputs import check_file_target, replace_file
from aselin.study.engine import CaseRun

__all__ = ["SUFFIXES", "StudyTable", "open_table", "read_table"]

SUFFIXES = (".csv", ".parquet")
_CSV_MARK = "# aselin study "
_PARQUET_KEY = b"aselin_study"


def _columns(meta: dict) -> list[str]:
    return ["case", "case_id", *meta["keys"], *meta["quantities"], "status", "elapsed_s"]


def _read_meta(path: Path) -> dict | None:
    """The study a file holds, or None when it is not an aselin study table."""
    try:
        if path.suffix == ".parquet":
            import pyarrow.parquet as pq

            meta = pq.read_schema(path).metadata or {}
            return json.loads(meta[_PARQUET_KEY]) if _PARQUET_KEY in meta else None
        with path.open(encoding="utf-8") as stream:
            first = stream.readline(1 << 20)
        return json.loads(first[len(_CSV_MARK) :]) if first.startswith(_CSV_MARK) else None
    except (OSError, ValueError, UnicodeDecodeError, KeyError):
        return None
    except Exception:  # pyarrow's own errors on a file that is not Parquet
        return None


def _cell(value: str) -> float:
    return math.nan if value == "" else float(value)


def read_table(path: Path | str) -> tuple[dict, list[dict]]:
    """(the study, its rows as dicts: numbers as floats, NaN where empty) of a study table."""
    path = Path(path)
    meta = _read_meta(path) if path.is_file() else None
    if meta is None:
        raise InputError("FILE", f"got {path}, which is not an aselin study table (.csv or .parquet)")
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        rows = pq.read_table(path).to_pylist()
        for row in rows:
            for k, v in row.items():
                if v is None and k not in ("status", "case_id"):
                    row[k] = math.nan
        return meta, rows
    text = path.read_text(encoding="utf-8")
    body = text.split("\n", 1)[1] if "\n" in text else ""
    if body and not body.endswith("\n"):  # the line a killed study was writing
        body = body[: body.rfind("\n") + 1]
    rows = []
    for record in csv.DictReader(io.StringIO(body)):
        row: dict = {"case": int(record["case"]), "case_id": record["case_id"], "status": record["status"]}
        for k in (*meta["keys"], *meta["quantities"], "elapsed_s"):
            row[k] = _cell(record[k])
        rows.append(row)
    return meta, rows


@dataclass
class StudyTable:
    """The open table of one study: its rows so far, and where they go."""

    path: Path
    meta: dict
    rows: list[dict] = field(default_factory=list)

    @property
    def done(self) -> frozenset[str]:
        return frozenset(r["case_id"] for r in self.rows)

    def close(self) -> None:
        """Create the file of a study that computed nothing new (every case failed to start)."""
        if not self.path.exists():
            self._write_all()

    def _write_all(self) -> None:
        if self.path.suffix == ".csv":
            text = _csv_header(self.meta) + "".join(_csv_line(r, self.meta) for r in self.rows)
            replace_file(self.path, lambda temporary: temporary.write_text(text, encoding="utf-8"), key="--out")
        else:
            self._write_parquet()

    def add(self, run: CaseRun) -> None:
        row = {
            "case": run.index,
            "case_id": run.case_id,
            **run.values,
            **run.quantities,
            "status": run.status,
            "elapsed_s": run.elapsed_s,
        }
        self.rows.append(row)
        if self.path.suffix == ".csv" and self.path.exists():
            with self.path.open("a", encoding="utf-8", newline="") as stream:
                stream.write(_csv_line(row, self.meta))
        else:
            self._write_all()

    def _write_parquet(self) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        columns = _columns(self.meta)
        types = {"case": pa.int64(), "case_id": pa.string(), "status": pa.string()}
        schema = pa.schema(
            [pa.field(c, types.get(c, pa.float64())) for c in columns],
            metadata={_PARQUET_KEY: json.dumps(self.meta, sort_keys=True).encode()},
        )
        table = pa.Table.from_pylist([{c: r[c] for c in columns} for r in self.rows], schema=schema)
        replace_file(self.path, lambda temporary: pq.write_table(table, temporary), key="--out")


def _csv_header(meta: dict) -> str:
    return _CSV_MARK + json.dumps(meta, sort_keys=True) + "\n" + ",".join(_columns(meta)) + "\n"


def _csv_line(row: dict, meta: dict) -> str:
    out = io.StringIO()
    cells = []
    for c in _columns(meta):
        v = row[c]
        cells.append("" if isinstance(v, float) and math.isnan(v) else repr(v) if isinstance(v, float) else v)
    csv.writer(out, lineterminator="\n").writerow(cells)
    return out.getvalue()


def open_table(path: Path | str, meta: dict, inputs: tuple[Path | str | None, ...] = ()) -> StudyTable:
    """The table at ``path`` for the study ``meta``: new, or the one an earlier run of the same
    study left (its rows kept, a half-written last line dropped); refused when it holds another
    study or is not aselin's."""
    target = Path(path)
    if target.suffix not in SUFFIXES:
        raise InputError("--out", f"got {path}, expected a .csv or .parquet file")
    target = check_file_target(
        target, inputs, key="--out", ours=lambda p: _read_meta(p) is not None, what="study table (.csv or .parquet)"
    )
    if not target.exists():
        return StudyTable(target, meta)  # created with its first row (or by close())
    old, rows = read_table(target)
    if old != json.loads(json.dumps(meta, sort_keys=True)):
        differs = sorted(k for k in {*old, *meta} if old.get(k) != meta.get(k))
        raise InputError(
            "--out",
            f"{path} holds another study (its {', '.join(differs)} differ): use another --out; nothing was touched",
        )
    table = StudyTable(target, meta, rows)
    if target.suffix == ".csv":  # rewritten whole once, without a half-written last line
        table._write_all()
    return table
