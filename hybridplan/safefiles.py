"""Opening and writing files in folders other users may share: never through a symbolic link.

A sweep's results folder, an explorer's ``--dir`` and a ``--plot`` target may lie in a folder where someone
else can plant a link named like a file we write (``runs.jsonl -> ~/.bashrc``).  Every write here opens with
``O_NOFOLLOW`` (a link is refused, not followed), creates new files with ``O_EXCL``, and replaces a file by
writing a temporary file made safely in the same folder (:func:`tempfile.mkstemp`) and renaming it over the
old name, which replaces a link itself rather than the file it points to.

Examples
--------
>>> import os, tempfile
>>> from hybridplan.safefiles import open_file, replace_file
>>> d = tempfile.mkdtemp()
>>> replace_file(os.path.join(d, "t.txt"), lambda fh: fh.write(b"ok"))
>>> os.symlink(os.path.join(d, "t.txt"), os.path.join(d, "link"))
>>> open_file(os.path.join(d, "link"), os.O_RDONLY)
Traceback (most recent call last):
...
hybridplan.exceptions.HybridPlanError: .../link: is a symbolic link; remove it (files here are never written or read through a link)
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path

from .exceptions import HybridPlanError
from .text import shown

__all__ = ["open_file", "replace_file", "create_file", "refuse_link", "NOFOLLOW"]

NOFOLLOW = getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
#: The process's umask, read once (setting it to read it is not thread-safe): a replaced file gets 0o644 under it.
_UMASK = os.umask(0o022)
os.umask(_UMASK)


def _link_error(path) -> HybridPlanError:
    return HybridPlanError(f"{shown(path)}: is a symbolic link; remove it (files here are never written or read "
                           f"through a link)")


def refuse_link(path) -> None:
    """A :class:`HybridPlanError` if ``path`` is a symbolic link (dangling or not)."""
    if os.path.islink(path):
        raise _link_error(path)


def open_file(path, flags: int, mode: int = 0o644) -> int:
    """``os.open`` that refuses a symbolic link and anything but a regular file; the descriptor.

    ``flags`` are ``os.open``'s (``O_NOFOLLOW`` and ``O_CLOEXEC`` are added).
    """
    try:
        fd = os.open(path, flags | NOFOLLOW, mode)
    except OSError as e:
        if e.errno == errno.ELOOP or (e.errno == errno.EEXIST and os.path.islink(path)):
            raise _link_error(path) from None
        raise
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise HybridPlanError(f"{shown(path)}: not a regular file")
    return fd


def create_file(path, data: bytes) -> None:
    """Write ``data`` to a new file ``path``; an existing name (a file or a link) is a ``FileExistsError``."""
    fd = open_file(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
    except BaseException:
        os.unlink(path)
        raise


def replace_file(path, write) -> None:
    """Replace ``path`` atomically: ``write(fh)`` fills a temporary file made in the same folder, which is then
    renamed over ``path`` (a link there is replaced, never followed; a reader never sees half a file)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, 0o644 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
