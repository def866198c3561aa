"""Where runs are kept: a resumable JSON-lines journal and its table, or memory.

Each finished run is appended, as one JSON line, to ``OUT/runs.jsonl`` in one
``O_APPEND`` write; its key is a hash of what defines the run.  Started again,
a run set reads the journal, cuts off a line torn by a kill, and runs only the
keys that are missing.  The table ``OUT/results.csv`` (or ``.parquet``) is
rewritten from the journal through a temporary file and an atomic rename, so it
never holds a half-written or duplicate row.  A lock on ``OUT/.lock`` stops two
writers from sharing a folder.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import warnings
from pathlib import Path

import pandas as pd

from ..exceptions import HybridPlanError, HybridPlanWarning, ParameterError
from ..optional import require

__all__ = ["canonical", "run_key", "ResultStore", "MemoryStore", "frame"]


def canonical(obj) -> str:
    """Compact JSON with sorted keys: the text a run key hashes."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def run_key(*parts) -> str:
    """A 16-hex-digit key for a run, from JSON-able parts (order matters, dict order does not).

    Numbers compare by value, so ``1`` and ``1.0`` differ (they reach a
    planner as different types); the CLI reads ``1`` as an int on every run.

    Examples
    --------
    >>> run_key("astar", "a.yaml", {"w": 1, "m": 8}) == run_key("astar", "a.yaml", {"m": 8, "w": 1})
    True
    """
    return hashlib.sha1(canonical(parts).encode()).hexdigest()[:16]


class ResultStore:
    """The journal and the table of a sweep folder.

    Parameters
    ----------
    out : path
        The sweep's folder (created).
    table : {"csv", "parquet"}
        Format of ``results.<table>``.

    Notes
    -----
    Use it as a context manager: entering takes an exclusive lock on the
    folder and repairs the journal's tail.
    """

    def __init__(self, out, table: str = "csv"):
        if table not in ("csv", "parquet"):
            raise ParameterError(f"table format must be 'csv' or 'parquet', got {table!r}")
        self.dir = Path(out)
        self.journal = self.dir / "runs.jsonl"
        self.table = self.dir / f"results.{table}"
        self.format = table
        self._fd = None
        self._lock = None

    def __enter__(self):
        self.dir.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.dir / ".lock", "w")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise HybridPlanError(f"another sweep is writing {self.dir}; wait for it or use another folder") from None
        self._repair()
        # one unbuffered O_APPEND write per run: a line is in the OS as soon as the call returns
        self._fd = os.open(self.journal, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        return self

    def __exit__(self, *exc):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        if self._lock:
            self._lock.close()  # closing releases the lock
        return False

    def _repair(self):
        """Cut a torn last line (a run killed mid-write) off the journal."""
        if not self.journal.exists():
            return
        data = self.journal.read_bytes()
        if data and not data.endswith(b"\n"):
            with open(self.journal, "r+b") as fh:
                fh.truncate(data.rfind(b"\n") + 1)

    def rows(self) -> dict:
        """Finished runs by key (the first row of a key wins; later copies are ignored).

        A line that is not a run record (not JSON, not an object with a text
        ``key``: a disk error, a hand edit) is skipped with a
        :class:`~hybridplan.exceptions.HybridPlanWarning` naming its line
        number; its run counts as missing and is computed again.
        """
        out = {}
        if not self.journal.exists():
            return out
        bad = []
        with open(self.journal, "rb") as fh:
            for n, raw in enumerate(fh, start=1):
                if not raw.endswith(b"\n"):
                    break  # torn tail of a writer that is not us; never read half a row
                try:
                    row = json.loads(raw.decode("utf-8"))
                except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
                    row = None
                if not isinstance(row, dict) or not isinstance(row.get("key"), str):
                    bad.append(n)
                    continue
                out.setdefault(row["key"], row)
        if bad:
            lines = ", ".join(map(str, bad[:10])) + (f" and {len(bad) - 10} more" if len(bad) > 10 else "")
            warnings.warn(f"{self.journal}: line(s) {lines} are not run records; skipped (those runs are computed "
                          f"again)", HybridPlanWarning, stacklevel=2)
        return out

    def append(self, row: dict):
        """Write one finished run and flush it to the OS (a kill of this process cannot lose it)."""
        data = (json.dumps(row, default=json_default) + "\n").encode()
        while data:  # a regular file takes it whole; loop in case the OS takes a part
            data = data[os.write(self._fd, data):]

    def write_table(self, df: pd.DataFrame):
        """Replace the table atomically (temporary file, then rename)."""
        tmp = self.table.with_name(self.table.name + ".tmp")
        if self.format == "csv":
            df.to_csv(tmp, index=False)
        else:
            require("pyarrow", "sweep", "a parquet table")
            df.to_parquet(tmp, index=False)
        os.replace(tmp, self.table)


def json_default(v):
    if hasattr(v, "item"):  # numpy scalars
        return v.item()
    return str(v)


def frame(rows: list[dict], first: list[str]) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    cols = [c for c in first if c in df.columns] + [c for c in df.columns if c not in first]
    return df[cols] if len(df.columns) else df


class MemoryStore:
    """A store for sweeps without a folder."""

    def __init__(self):
        self._rows = {}

    def rows(self):
        return dict(self._rows)

    def append(self, row):
        self._rows.setdefault(row["key"], row)

    def write_table(self, df):
        pass
