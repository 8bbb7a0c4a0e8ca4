"""A study's table: one row per case, as CSV or Parquet by the file's suffix, kept as cases complete.

Columns: ``case`` (its index in the study), ``case_id`` (:func:`aselin.study.cases.case_id`),
the varied keys, the quantities (empty / null where the model has none), the case's own
``clearance_speed`` (1.15 V_D) and ``sweep_top`` [m/s], ``status`` ("ok" or the one-line error)
and ``elapsed_s``. What the study is (design, hinge, grids, random keys,
seed, quantities, aselin's version, the clearance speed) is kept with it: the CSV's first line,
``# aselin study {json}``, and the Parquet file's schema metadata (key ``aselin_study``).

A CSV grows by whole lines, flushed as each case completes. A Parquet file cannot grow so: each
case's row is appended to its journal ``.NAME.journal`` (the study's line, then JSON lines,
flushed), and the file is rewritten through a temporary sibling and a rename from time to time
(at most a twentieth of the study's time; every 2 s at most often) and at the end, when the
journal goes; reading the table or resuming the study takes the journal's rows too (a journal of
another study is refused). Either way a killed study leaves every completed case. A case whose
worker was lost past Dask's retry is run again on resume, its row replaced (a CSV is rewritten
whole at the end). A file aselin did not write, or that holds another study, is never touched.
"""

from __future__ import annotations

import csv
import io
import json
import math
import time
from dataclasses import dataclass, field
from glob import escape as glob_escape
from pathlib import Path

from aselin.errors import InputError
from aselin.outputs import check_file_target, check_interrupts, replace_file
from aselin.study.engine import WORKER_LOST, CaseRun, one_line

__all__ = ["SUFFIXES", "StudyTable", "open_table", "read_table"]

SUFFIXES = (".csv", ".parquet")
_CSV_MARK = "# aselin study "
_PARQUET_KEY = b"aselin_study"
PARQUET_EVERY_S = 2.0  # [s] the Parquet file rewritten at most this often ...
PARQUET_SHARE = 20.0  # ... and at most once in this many times the time its last rewrite took


def _columns(meta: dict) -> list[str]:
    return ["case", "case_id", *_numbers(meta)[:-1], "status", "elapsed_s"]


def _numbers(meta: dict) -> tuple[str, ...]:
    return (*meta["keys"], *meta["quantities"], "clearance_speed", "sweep_top", "elapsed_s")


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
    except Exception:  # unreadable, not JSON, or pyarrow's own errors on a file that is not Parquet
        return None


def _cell(value: str) -> float:
    return math.nan if value == "" else float(value)


def _records(path: Path, meta: dict) -> list[dict]:
    """The file's rows as they are stored (strings from a CSV, typed from Parquet)."""
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        return pq.read_table(path).to_pylist() + _journal_rows(path, meta)
    text = path.read_text(encoding="utf-8")
    body = text.split("\n", 1)[1] if "\n" in text else ""
    if body and not body.endswith("\n"):  # the line a killed study was writing
        body = body[: body.rfind("\n") + 1]
    reader = csv.DictReader(io.StringIO(body))
    if reader.fieldnames is not None and list(reader.fieldnames) != _columns(meta):
        raise ValueError("its header is not the study's columns")
    return list(reader)


def read_table(path: Path | str) -> tuple[dict, list[dict]]:
    """(the study, its rows as dicts: numbers as floats, NaN where empty, each case once) of a
    study table; an :class:`InputError` naming the row that cannot be read."""
    path = Path(path)
    meta = _read_meta(path) if path.is_file() else None
    if meta is None:
        raise InputError("FILE", f"got {path}, which is not an aselin study table (.csv or .parquet)")
    rows: list[dict] = []
    where: dict[str, int] = {}
    try:
        records = _records(path, meta)
    except Exception as err:  # a table edited by hand, or cut short: said, never a traceback
        raise InputError("FILE", f"{path} cannot be read as its study's table ({one_line(err)})") from None
    for number, record in enumerate(records, start=1):
        try:
            if path.suffix == ".csv" and (None in record or None in record.values()):
                raise ValueError(f"{len(record) - (None in record)} cells where the study has {len(_columns(meta))}")
            row: dict = {"case": int(record["case"]), "case_id": str(record["case_id"])}
            row["status"] = str(record["status"])
            for k in _numbers(meta):
                v = record[k]
                row[k] = math.nan if v is None else _cell(v) if isinstance(v, str) else float(v)
        except (KeyError, TypeError, ValueError) as err:
            raise InputError(
                "FILE", f"{path}: row {number} cannot be read ({one_line(err)}): fix or remove it"
            ) from None
        if row["case_id"] in where:  # a case run again (its worker was lost): the last run's row, in place
            rows[where[row["case_id"]]] = row
        else:
            where[row["case_id"]] = len(rows)
            rows.append(row)
    return meta, rows


def _journal(path: Path) -> Path:
    return path.parent / f".{path.name}.journal"


def _journal_head(meta: dict) -> str:
    """A journal's first line: the study it belongs to."""
    return _CSV_MARK + json.dumps(meta, sort_keys=True) + "\n"


def _journal_rows(path: Path, meta: dict) -> list[dict]:
    """The rows a Parquet table's journal holds beyond the file (none when there is no journal);
    a last line a killed study was writing is dropped; a journal of another study is refused."""
    journal = _journal(path)
    try:
        text = journal.read_text(encoding="utf-8")
    except FileNotFoundError:
        return []
    if not text.startswith(_journal_head(meta)):
        raise ValueError(f"{journal} beside it is not its journal: remove it if the table is whole without it")
    return [json.loads(line) for line in text.split("\n")[1:-1]]


@dataclass
class StudyTable:
    """The open table of one study: its rows so far, and where they go; ``lock`` keeps a second
    study from writing the same file at the same time."""

    path: Path
    meta: dict
    rows: list[dict] = field(default_factory=list)
    lock: object = None

    written: float = 0.0  # time.perf_counter() when the Parquet file was last rewritten
    cost: float = 0.0  # [s] that rewrite took

    def __post_init__(self) -> None:
        self._where = {r["case_id"]: i for i, r in enumerate(self.rows)}  # each case's row
        self._replaced = False  # a row run again: a CSV then has its old line too, until close()

    @property
    def done(self) -> frozenset[str]:
        """The cases not to run again: all but those whose worker was lost."""
        return frozenset(r["case_id"] for r in self.rows if not r["status"].startswith(WORKER_LOST))

    def close(self) -> None:
        """Write what the file lacks (a study that computed nothing new; a Parquet file's journal),
        and let another study have it."""
        if not self.path.exists() or self._replaced or _journal(self.path).exists():
            self._write_all()
        if self.lock is not None:
            self.lock.close()  # the lock goes with its descriptor
            self.lock = None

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
            "clearance_speed": run.clearance_speed,
            "sweep_top": run.sweep_top,
            "status": run.status,
            "elapsed_s": run.elapsed_s,
        }
        if run.case_id in self._where:  # run again (its worker was lost): the new row replaces it
            self.rows[self._where[run.case_id]] = row
            self._replaced = True
        else:
            self._where[run.case_id] = len(self.rows)
            self.rows.append(row)
        if self.path.suffix == ".csv" and self.path.exists():
            with self.path.open("a", encoding="utf-8", newline="") as stream:
                stream.write(_csv_line(row, self.meta))
        elif self.path.suffix == ".csv" or not self.path.exists():
            self._write_all()
        else:
            journal = _journal(self.path)
            try:
                with journal.open("a", encoding="utf-8") as stream:
                    stream.write((_journal_head(self.meta) if stream.tell() == 0 else "") + json.dumps(row) + "\n")
            except OSError as err:
                raise InputError("--out", f"cannot write {journal} ({err.strerror or err})") from None
            if time.perf_counter() - self.written >= max(PARQUET_EVERY_S, PARQUET_SHARE * self.cost):
                self._write_all()
        check_interrupts()  # the row kept: a Ctrl-C that a library swallowed stops the study here

    def _write_parquet(self) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        columns = _columns(self.meta)
        types = {"case": pa.int64(), "case_id": pa.string(), "status": pa.string()}
        schema = pa.schema(
            [pa.field(c, types.get(c, pa.float64())) for c in columns],
            metadata={_PARQUET_KEY: json.dumps(self.meta, sort_keys=True).encode()},
        )
        start = time.perf_counter()
        table = pa.Table.from_pylist([{c: r[c] for c in columns} for r in self.rows], schema=schema)
        replace_file(self.path, lambda temporary: pq.write_table(table, temporary), key="--out")
        try:
            _journal(self.path).unlink(missing_ok=True)  # its rows are in the file now
        except OSError as err:
            raise InputError("--out", f"cannot remove {_journal(self.path)} ({err.strerror or err})") from None
        self.written = time.perf_counter()
        self.cost = self.written - start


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


def _locked(target: Path):
    """An exclusive lock on ``target``'s sibling ``.NAME.lock`` (an open file; closing it frees
    the lock), or an :class:`InputError` when another study holds it."""
    import fcntl

    try:
        stream = (target.parent / f".{target.name}.lock").open("a")
    except OSError as err:
        raise InputError("--out", f"cannot write in {target.parent} ({err.strerror or err})") from None
    try:
        fcntl.flock(stream, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        stream.close()
        raise InputError(
            "--out", f"{target} is being written by another aselin study now: wait for it, or use another --out"
        ) from None
    for stale in target.parent.glob(glob_escape(f".{target.name}.") + "*.tmp"):  # of a study killed mid-write
        stale.unlink(missing_ok=True)
    return stream


def open_table(path: Path | str, meta: dict, inputs: tuple[Path | str | None, ...] = ()) -> StudyTable:
    """The table at ``path`` for the study ``meta``: new, or the one an earlier run of the same
    study left (its rows kept, each case once, a half-written last line dropped); refused when it
    holds another study, is not aselin's, or another study is writing it."""
    target = Path(path)
    if target.suffix not in SUFFIXES:
        raise InputError("--out", f"got {path}, expected a .csv or .parquet file")
    target = check_file_target(
        target, inputs, key="--out", ours=lambda p: _read_meta(p) is not None, what="study table (.csv or .parquet)"
    )
    lock = _locked(target)
    try:
        return _opened(target, meta, lock, path)
    except BaseException:
        lock.close()
        raise


def _opened(target: Path, meta: dict, lock, path: Path | str) -> StudyTable:
    if not target.exists():
        return StudyTable(target, meta, lock=lock)  # created with its first row (or by close())
    old, rows = read_table(target)
    if old != json.loads(json.dumps(meta, sort_keys=True)):
        differs = sorted(k for k in {*old, *meta} if old.get(k) != meta.get(k))
        raise InputError(
            "--out",
            f"{path} holds another study (its {', '.join(differs)} differ): use another --out; nothing was touched",
        )
    table = StudyTable(target, meta, rows, lock)
    table._write_all()  # rewritten whole once: each case once, no half-written last line
    return table
