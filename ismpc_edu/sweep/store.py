"""The results table of sweeps: one Parquet file, one row per run, written as rows arrive.

:class:`ResultStore` keeps the rows of a file (those of earlier sweeps too: a file can
hold several specs) and rewrites the file **atomically** (a temporary file, then
``os.replace``) whenever new rows have arrived and ``flush_every`` seconds have passed,
and at the end (a table whose rewrite takes ``w`` seconds is rewritten at most every
``10 w``). A reader never sees a half-written file; a killed worker loses only its
unfinished run (finished rows are in the driver, and on disk at the next flush); a killed
driver loses at most the last ``flush_every`` seconds.

Resume: :meth:`ResultStore.finished` gives the hashes of runs that need not run again
(status ``ok`` or ``error``: an error is a property of the run) -- of the ok rows, only
those holding every metric the spec asks for (all of the summary's keys when it names
none; the ``metric_set`` column, or for an older row the table's columns): a run whose
row lacks a metric is run again, never left empty. Runs recorded as ``crashed`` (their
worker died) are run again, and their new row replaces the old one.

Safety: the temporary file is created by :func:`tempfile.mkstemp` beside the table
(:mod:`~ismpc_edu.sim.safe_files`: random name, no symlink followed) and removed if the
write fails. A write that fails during a sweep (a full disk) is said once and retried at
the next flush, the rows staying in memory; if the last one fails, the rows are written
to a fallback file (:attr:`ResultStore.kept`). A file that is no Parquet table, or no
sweep table, is refused with one line (:func:`read_table`). The table's metadata holds
:class:`~ismpc_edu.sweep.provenance.TableInfo` (the specs that wrote it).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.sim.safe_files import Written, atomic_file, fallback_path
from ismpc_edu.sweep.provenance import KEY, TableInfo

#: Statuses that resume keeps (``crashed`` runs are retried).
FINAL_STATUSES = ("ok", "error")


#: Columns every sweep table has.
REQUIRED = ("params_hash", "status")


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def read_table(path: str | Path) -> pd.DataFrame:
    """Read a sweep table (Parquet).

    Raises
    ------
    ParameterError
        In one line, when the file does not exist, is no readable Parquet file (truncated,
        another format) or is no sweep table (no ``params_hash`` / ``status`` column).
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"sweep table {str(p)!r} does not exist")
    try:
        table = pd.read_parquet(p, engine="pyarrow")
    except Exception as exc:  # noqa: BLE001 - pyarrow raises several kinds
        raise ParameterError(f"sweep table {str(p)!r} is not a readable Parquet file "
                             f"({_first_line(exc)})") from None
    missing = [c for c in REQUIRED if c not in table.columns]
    if missing:
        raise ParameterError(f"{str(p)!r} is a Parquet file but no sweep table (no "
                             f"{' / '.join(missing)} column); was it written by ismpc-edu "
                             f"sweep? Choose another --out")
    return table


def read_info(path: str | Path) -> TableInfo | None:
    """The metadata of a sweep table (None for a table written without it)."""
    import pyarrow.parquet as pq

    try:
        meta = pq.read_schema(Path(path)).metadata or {}
    except Exception:  # noqa: BLE001 - read_table says what is wrong
        return None
    return TableInfo.from_bytes(meta.get(KEY))


def remove_stale_temporaries(path: str | Path) -> list[Path]:
    """Remove the temporary files a killed writer of ``path`` left beside it (call it
    holding the table's lock: no other writer is then writing); returns them."""
    p = Path(path)
    gone = []
    for pattern in (f".{p.name}.*.tmp.parquet", f".{p.name}.*.tmp"):
        for tmp in p.parent.glob(pattern):
            if tmp.is_file() and not tmp.is_symlink():
                tmp.unlink(missing_ok=True)
                gone.append(tmp)
    return gone


def covers(row: dict[str, Any], metrics: Sequence[str] | None, columns: Iterable[str]) -> bool:
    """Whether a finished row has every one of ``metrics`` (None: every key a run's
    summary has now, :func:`~ismpc_edu.sweep.metric_names.lip_metrics`); an error row
    always does (the error is the run's outcome)."""
    if row.get("status") == "error":
        return True
    from ismpc_edu.sweep.metric_names import lip_metrics

    wanted = set(lip_metrics() if metrics is None else metrics)
    have = row.get("metric_set")
    if isinstance(have, str) and have != "*":
        return wanted <= set(have.split(","))
    # a row from before the metric set was recorded: what its table has columns for
    cols = set(columns)
    return all(m in cols or f"applied_{m}" in cols for m in wanted)


def _for_parquet(df: pd.DataFrame) -> pd.DataFrame:
    """Object columns with NaN holes (error rows) as None, so pyarrow infers one type."""
    out = df
    for c in out.columns:
        if out[c].dtype == object:
            col = out[c]
            out[c] = col.where(col.notna(), None)
    return out


class ResultStore:
    """Rows of a sweep table, in memory and (with ``path``) in a Parquet file.

    Parameters
    ----------
    path : str, Path or None
        The Parquet file; None keeps the rows in memory only.
    flush_every : float
        Least time between two rewrites of the file (s), raised to 10x the time the last
        rewrite took; 0 writes at every new row batch, however long it takes.
    read : bool
        Read the rows of an existing file (False: start empty; the file is replaced at
        the first write).
    """

    def __init__(self, path: str | Path | None = None, flush_every: float = 1.0,
                 read: bool = True) -> None:
        self.path = Path(path) if path is not None else None
        if self.path is not None and self.path.suffix != ".parquet":
            raise ParameterError(f"out must end in .parquet, got {str(self.path)!r}")
        self.flush_every = float(flush_every)
        self._rows: dict[str, dict[str, Any]] = {}
        self._columns: list[str] = []
        self._dirty = False
        self._last_flush = 0.0
        self._write_s = 0.0
        #: the table's metadata (None: written without it, or a new table)
        self.info: TableInfo | None = None
        #: where the rows went when the last write to ``path`` failed (else None)
        self.kept: Written | None = None
        self._warned = False
        if read and self.path is not None and self.path.is_file():
            old = read_table(self.path)
            self.info = read_info(self.path)
            self._columns = list(old.columns)
            for rec in old.to_dict("records"):
                self._rows[str(rec["params_hash"])] = rec

    # ------------------------------------------------------------------ content
    def __len__(self) -> int:
        return len(self._rows)

    def finished(self, metrics: Sequence[str] | None = None) -> set[str]:
        """Hashes of runs that resume skips: status ok or error, and (ok rows) computed
        with every one of ``metrics`` (None: all metrics)."""
        return {h for h, r in self._rows.items() if r.get("status") in FINAL_STATUSES
                and covers(r, metrics, self._columns)}

    def hashes(self) -> list[str]:
        """Hashes of all rows."""
        return list(self._rows)

    def versions(self) -> list[Any]:
        """The ``version`` of each row."""
        return [r.get("version") for r in self._rows.values()]

    def reset(self) -> None:
        """Forget every row (a table started anew)."""
        self._rows.clear()
        self._columns = []
        self.info = None
        self._dirty = True

    def add(self, rows: Iterable[dict[str, Any]]) -> None:
        """Add (or replace, by hash) rows, then flush if it is time."""
        for row in rows:
            for k in row:
                if k not in self._columns:
                    self._columns.append(k)
            self._rows[str(row["params_hash"])] = dict(row)
            self._dirty = True
        self.flush(force=False)

    def order(self, hashes: Iterable[str]) -> None:
        """Put the rows of ``hashes`` first, in that order (the others keep theirs), so a
        finished table is in the spec's order whatever the order the runs finished in."""
        first = list(dict.fromkeys(h for h in hashes if h in self._rows))
        seen = set(first)
        rest = [h for h in self._rows if h not in seen]
        new = {h: self._rows[h] for h in first + rest}
        if list(new) != list(self._rows):
            self._rows = new
            self._dirty = True

    def frame(self, hashes: Iterable[str] | None = None) -> pd.DataFrame:
        """The table (all rows, or those of ``hashes`` in that order)."""
        if hashes is None:
            recs = list(self._rows.values())
        else:
            recs = [self._rows[h] for h in hashes if h in self._rows]
        return _for_parquet(pd.DataFrame.from_records(recs, columns=self._columns))

    # ------------------------------------------------------------------ file
    def _write(self, path: Path) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(self.frame(), preserve_index=False)
        if self.info is not None:
            meta = dict(table.schema.metadata or {})
            meta[KEY] = self.info.to_bytes()
            table = table.replace_schema_metadata(meta)
        with atomic_file(path) as fh:
            pq.write_table(table, fh)

    def flush(self, force: bool = True) -> None:
        """Rewrite the file atomically if there are new rows (and, unless ``force``, if
        ``flush_every`` seconds have passed since the last write).

        A failed write during the sweep (``force=False``) is said once on stderr and
        tried again at the next flush; a failed final write (``force=True``) writes the
        rows to a fallback file instead and sets :attr:`kept`.
        """
        if self.path is None or not self._dirty:
            return
        now = time.monotonic()
        gap = max(self.flush_every, 10 * self._write_s) if self.flush_every > 0 else 0.0
        if not force and now - self._last_flush < gap:
            return
        try:
            self._write(self.path)
        except OSError as exc:
            self._last_flush = time.monotonic()
            if not force:
                if not self._warned:
                    print(f"ismpc-edu: warning: could not write {str(self.path)!r} "
                          f"({exc.strerror or exc}); the rows are kept in memory and "
                          f"written again later", file=sys.stderr)
                    self._warned = True
                return
            other = fallback_path(self.path)
            self._write(other)
            self.kept = Written(other, self.path, exc.strerror or str(exc))
            self._dirty = False
            return
        self.kept = None
        self._dirty = False
        self._last_flush = time.monotonic()
        # a big table is rewritten less often: writing stays under ~10 % of the time
        self._write_s = self._last_flush - now
