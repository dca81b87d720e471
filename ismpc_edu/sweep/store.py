"""The results table of sweeps: one Parquet file, one row per run, written as rows arrive.

:class:`ResultStore` keeps the rows of a file (those of earlier sweeps too: a file can
hold several specs) and rewrites the file **atomically** (a temporary file, then
``os.replace``) whenever new rows have arrived and ``flush_every`` seconds have passed,
and at the end (a table whose rewrite takes ``w`` seconds is rewritten at most every
``10 w``). A reader never sees a half-written file; a killed worker loses only its
unfinished run (finished rows are in the driver, and on disk at the next flush); a killed
driver loses at most the last ``flush_every`` seconds.

Resume: :meth:`ResultStore.finished` gives the hashes of runs that need not run again
(status ``ok`` or ``error``: an error is a property of the run). Runs recorded as
``crashed`` (their worker died) are run again, and their new row replaces the old one.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import pandas as pd

from ismpc_edu.core.exceptions import ParameterError

#: Statuses that resume keeps (``crashed`` runs are retried).
FINAL_STATUSES = ("ok", "error")


def read_table(path: str | Path) -> pd.DataFrame:
    """Read a sweep table (Parquet)."""
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"sweep table {str(p)!r} does not exist")
    return pd.read_parquet(p, engine="pyarrow")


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
    """

    def __init__(self, path: str | Path | None = None, flush_every: float = 1.0) -> None:
        self.path = Path(path) if path is not None else None
        if self.path is not None and self.path.suffix != ".parquet":
            raise ParameterError(f"out must end in .parquet, got {str(self.path)!r}")
        self.flush_every = float(flush_every)
        self._rows: dict[str, dict[str, Any]] = {}
        self._columns: list[str] = []
        self._dirty = False
        self._last_flush = 0.0
        self._write_s = 0.0
        if self.path is not None and self.path.is_file():
            old = read_table(self.path)
            self._columns = list(old.columns)
            for rec in old.to_dict("records"):
                self._rows[str(rec["params_hash"])] = rec

    # ------------------------------------------------------------------ content
    def __len__(self) -> int:
        return len(self._rows)

    def finished(self) -> set[str]:
        """Hashes of runs that resume skips (status ok or error)."""
        return {h for h, r in self._rows.items() if r.get("status") in FINAL_STATUSES}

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
    def flush(self, force: bool = True) -> None:
        """Rewrite the file atomically if there are new rows (and, unless ``force``, if
        ``flush_every`` seconds have passed since the last write)."""
        if self.path is None or not self._dirty:
            return
        now = time.monotonic()
        gap = max(self.flush_every, 10 * self._write_s) if self.flush_every > 0 else 0.0
        if not force and now - self._last_flush < gap:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self.frame().to_parquet(tmp, engine="pyarrow", index=False)
        os.replace(tmp, self.path)
        self._dirty = False
        self._last_flush = time.monotonic()
        # a big table is rewritten less often: writing stays under ~10 % of the time
        self._write_s = self._last_flush - now
