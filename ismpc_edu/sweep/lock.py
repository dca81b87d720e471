"""One writer per sweep table: an advisory lock on ``--out``.

:class:`TableLock` takes an exclusive :func:`fcntl.flock` on a lock file beside the table
(``.NAME.parquet.lock``, opened without following symlinks). A second sweep writing the
same table is refused at once with a message naming the holder (``wait=0``, the CLI's
default), or waits for the first one to finish (``wait`` seconds, or ``None``: as long
as it takes) and then resumes from the first one's rows: the writer holds the lock from
before it reads the table until after its last write, so neither loses rows.

The lock is released by the kernel when the process ends, however it ends (``kill -9``
too): there are no stale locks. The lock file is removed on release; a writer that got
the lock on a file removed meanwhile notices (the inode changed) and takes it again.
"""

from __future__ import annotations

import contextlib
import os
import socket
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType

from ismpc_edu.core.exceptions import ParameterError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no locking
    fcntl = None  # type: ignore[assignment]

#: How often a waiting writer tries again (s).
POLL_S = 0.2


class TableBusy(ParameterError):
    """Another process holds the lock of the table."""


def lock_path(table: str | os.PathLike[str]) -> Path:
    """The lock file of ``table``: hidden, beside it."""
    p = Path(table)
    return p.with_name(f".{p.name}.lock")


class TableLock:
    """Exclusive lock on a sweep table, as a context manager.

    Parameters
    ----------
    table : path
        The Parquet table (need not exist yet; its folder must).
    wait : float or None
        Seconds to wait for another writer to finish (0: refuse at once; None: no limit).
    notify : callable, optional
        Called once with a line saying whom it waits for, when it starts waiting.
    """

    def __init__(self, table: str | os.PathLike[str], wait: float | None = 0.0,
                 notify: Callable[[str], None] | None = None) -> None:
        if wait is not None and (isinstance(wait, bool) or not wait >= 0):
            raise ParameterError(f"wait must be None or a number of seconds >= 0, got {wait!r}")
        self.table = Path(table)
        self.path = lock_path(self.table)
        self.wait = wait
        self.notify = notify
        self._fd: int | None = None

    def _open(self) -> int:
        flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(
            os, "O_CLOEXEC", 0)
        try:
            return os.open(self.path, flags, 0o644)
        except OSError as exc:
            raise ParameterError(f"sweep table {str(self.table)!r}: cannot create its lock "
                                 f"file {str(self.path)!r}: {exc.strerror or exc}") from None

    def _holder(self) -> str:
        with contextlib.suppress(OSError):
            text = self.path.read_text(encoding="utf-8").strip()
            if text:
                return text
        return "another process"

    def acquire(self) -> TableLock:
        """Take the lock (waiting as ``wait`` says); raise :class:`TableBusy` if not."""
        if fcntl is None:  # pragma: no cover
            return self
        deadline = None if self.wait is None else time.monotonic() + self.wait
        told = False
        while True:
            fd = self._open()
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                if deadline is not None and time.monotonic() >= deadline:
                    waited = f" (waited {self.wait:g} s)" if self.wait else ""
                    raise TableBusy(
                        f"sweep table {str(self.table)!r} is being written by "
                        f"{self._holder()}{waited}; wait for it to finish (or pass --wait "
                        f"SECONDS), or choose another --out") from None
                if self.notify is not None and not told:
                    limit = "" if self.wait is None else f" (at most {self.wait:g} s)"
                    self.notify(f"waiting for {self._holder()}, which is writing "
                                f"{str(self.table)!r}{limit}")
                    told = True
                time.sleep(POLL_S)
                continue
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path, follow_symlinks=False).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # the previous holder removed the file we locked: lock again
                os.close(fd)
                continue
            os.ftruncate(fd, 0)
            os.write(fd, f"pid {os.getpid()} on {socket.gethostname()} since "
                         f"{time.strftime('%H:%M:%S')}".encode())
            self._fd = fd
            return self

    def release(self) -> None:
        """Remove the lock file and release the lock."""
        if self._fd is None:
            return
        with contextlib.suppress(OSError):
            os.unlink(self.path)
        with contextlib.suppress(OSError):
            fcntl.flock(self._fd, fcntl.LOCK_UN)
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> TableLock:
        return self.acquire()

    def __exit__(self, et: type[BaseException] | None, ev: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.release()
