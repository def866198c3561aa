"""Where runs are kept: a resumable JSON-lines journal and its table, or memory.

Each finished run is appended, as one JSON line, to ``OUT/runs.jsonl`` in one
``O_APPEND`` write; its key is a hash of what defines the run.  Started again,
a run set reads the journal, cuts off a line torn by a kill, and runs only the
keys that are missing.  The table ``OUT/results.csv`` (or ``.parquet``) is
rewritten from the journal through a temporary file and an atomic rename, so it
never holds a half-written or duplicate row.  A lock on ``OUT/.lock`` stops two
writers from sharing a folder.  Nothing in the folder is opened through a
symbolic link (:mod:`hybridplan.safefiles`): a link planted there is refused.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import math
import numbers
import os
import stat
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from ..exceptions import HybridPlanError, HybridPlanWarning, ParameterError
from ..checks import as_path
from ..optional import require
from ..safefiles import open_file, refuse_link, replace_file
from ..text import shown, strict_json
from ..text import excerpt

__all__ = ["canonical", "run_key", "files_digest", "ResultStore", "MemoryStore", "frame", "parquet_ready"]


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


def files_digest(paths) -> str:
    """A 12-hex-digit hash of the names and contents of files (what a run reads, so an edit is a new run).

    Only regular files are read (a FIFO would block); another kind, or a file that cannot be read, is hashed
    as what it is.
    """
    h = hashlib.sha1()
    for p in paths:
        h.update(os.fsencode(Path(p).name) + b"\0")
        try:
            st = os.stat(p)
            if not stat.S_ISREG(st.st_mode):
                h.update(f"<not a regular file: {stat.S_IFMT(st.st_mode)}>".encode())
                continue
            with open(p, "rb") as fh:
                for chunk in iter(lambda: fh.read(1 << 20), b""):
                    h.update(chunk)
        except (OSError, ValueError):
            h.update(b"<unreadable>")
        h.update(b"\0")
    return h.hexdigest()[:12]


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
            raise ParameterError(f"table format must be 'csv' or 'parquet', got {excerpt(table)}")
        self.dir = Path(as_path(out, "out (the sweep's folder)"))
        self.journal = self.dir / "runs.jsonl"
        self.table = self.dir / f"results.{table}"
        self.format = table
        #: Entries of the folder that must not be links (a notebook sweep adds its subfolders).
        self.links_refused = ()
        self._fd = None
        self._lock = None

    def __enter__(self):
        self.dir.mkdir(parents=True, exist_ok=True)
        for entry in (self.table, *self.links_refused):  # a planted link is refused, never written through
            refuse_link(entry)
        lock = open_file(self.dir / ".lock", os.O_RDWR | os.O_CREAT)  # never truncated, never a link
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(lock)
            raise HybridPlanError(f"another sweep is writing {shown(self.dir)}; wait for it or use another "
                                  f"folder") from None
        self._lock = lock
        try:
            # one unbuffered O_APPEND write per run: a line is in the OS as soon as the call returns
            self._fd = open_file(self.journal, os.O_RDWR | os.O_APPEND | os.O_CREAT)
            self._repair()
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        if self._lock is not None:
            os.close(self._lock)  # closing releases the lock
            self._lock = None
        return False

    def _read(self) -> bytes:
        """The journal's bytes, read through the descriptor opened without following links."""
        size = os.fstat(self._fd).st_size
        chunks, at = [], 0
        while at < size:
            chunk = os.pread(self._fd, min(size - at, 1 << 24), at)
            if not chunk:
                break
            chunks.append(chunk)
            at += len(chunk)
        return b"".join(chunks)

    def _repair(self):
        """Cut a torn last line (a run killed mid-write) off the journal."""
        data = self._read()
        if data and not data.endswith(b"\n"):
            os.ftruncate(self._fd, data.rfind(b"\n") + 1)

    def rows(self, check=None) -> dict:
        """Finished runs by key (the first valid record of a key wins; later copies are ignored).

        A line that is not a run record (not JSON, not an object with a text
        ``key``: a disk error, a hand edit), or that ``check(row)`` refuses
        (it returns what is wrong: a forged or truncated record), is skipped
        with a :class:`~hybridplan.exceptions.HybridPlanWarning` naming its
        line number; its run counts as missing and is computed again.
        """
        out = {}
        if self._fd is not None:
            lines = self._read().splitlines(keepends=True)
        elif self.journal.exists() or self.journal.is_symlink():
            with os.fdopen(open_file(self.journal, os.O_RDONLY), "rb") as fh:
                lines = fh.readlines()
        else:
            return out
        bad, why = [], {}
        for n, raw in enumerate(lines, start=1):
            if not raw.endswith(b"\n"):
                break  # torn tail of a writer that is not us; never read half a row
            try:
                row = json.loads(raw.decode("utf-8"))
            except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
                row = None
            if not isinstance(row, dict) or not isinstance(row.get("key"), str):
                bad.append(n)
                continue
            if row["key"] in out:
                continue
            wrong = check(row) if check is not None else None
            if wrong:
                why[n] = wrong
                continue
            out[row["key"]] = row
        if bad:
            lines = ", ".join(map(str, bad[:10])) + (f" and {len(bad) - 10} more" if len(bad) > 10 else "")
            warnings.warn(f"{shown(self.journal)}: line(s) {lines} are not run records; skipped (those runs are "
                          f"computed again)", HybridPlanWarning, stacklevel=2)
        for k, (n, wrong) in enumerate(why.items()):
            if k == 10:
                warnings.warn(f"{shown(self.journal)}: {len(why) - 10} more records refused", HybridPlanWarning,
                              stacklevel=2)
                break
            warnings.warn(f"{shown(self.journal)}:{n}: not a record of this run: {wrong}; it is computed again",
                          HybridPlanWarning, stacklevel=2)
        return out

    def append(self, row: dict):
        """Write one finished run and flush it to the OS (a kill of this process cannot lose it).

        The line is strict JSON: a NaN or an infinity is written as ``null``.
        """
        data = (strict_json(row) + "\n").encode()
        while data:  # a regular file takes it whole; loop in case the OS takes a part
            data = data[os.write(self._fd, data):]

    def write_table(self, df: pd.DataFrame):
        """Replace the table atomically (a temporary file made safely in the folder, then a rename)."""
        if self.format == "csv":
            replace_file(self.table, lambda fh: df.to_csv(fh, index=False, encoding="utf-8"))
        else:
            require("pyarrow", "parquet", "a parquet table")
            typed = parquet_ready(df)
            replace_file(self.table, lambda fh: typed.to_parquet(fh, index=False))


def _kind(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "bool"
    if isinstance(v, numbers.Number):
        return "number"
    return "text" if isinstance(v, str) else "other"


def parquet_ready(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with every column that mixes kinds of values (numbers and text, truth values and numbers, lists)
    as text, which parquet's typed columns can hold; missing values stay missing.

    >>> t = parquet_ready(pd.DataFrame({"v": [1, "a", None], "n": [1, 2.5, None]}))
    >>> t["v"].tolist()[:2], bool(t["v"].isna()[2]), t["n"].tolist()[:2]
    (['1', 'a'], True, [1.0, 2.5])
    """
    out = df.copy()
    for name in out.columns:
        col = out[name]
        if col.dtype != object:
            continue
        kinds = {_kind(v) for v in col if v is not None and not (isinstance(v, float) and math.isnan(v))}
        if len(kinds) > 1 or "other" in kinds:
            out[name] = [None if v is None or (isinstance(v, float) and math.isnan(v)) else str(v) for v in col]
    return out


def frame(rows: list[dict], first: list[str]) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    cols = [c for c in first if c in df.columns] + [c for c in df.columns if c not in first]
    return df[cols] if len(df.columns) else df


class MemoryStore:
    """A store for sweeps without a folder."""

    def __init__(self):
        self._rows = {}

    def rows(self, check=None):
        return dict(self._rows)

    def append(self, row):
        self._rows.setdefault(row["key"], row)

    def write_table(self, df):
        pass
