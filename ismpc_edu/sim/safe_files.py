"""Writing output files safely: checked before the work, written atomically, kept on failure.

* :func:`check_writable` -- before any work: the folder exists and a file can be created
  in it, the path is no folder and, if it exists, may be written; else a
  :class:`~ismpc_edu.core.exceptions.ParameterError` naming the path (exit code 2 in the CLI).
* :func:`atomic_path` / :func:`atomic_file` -- the file is written to a temporary file
  created with :func:`tempfile.mkstemp` *in the destination folder* (a fresh random name,
  ``O_CREAT | O_EXCL``: a planted file or symlink of that name is never opened), then
  moved over the destination with :func:`os.replace` (a symlink at the destination is
  replaced, its target is not written). The temporary file is removed on every failure
  path (an exception of the writer, a full disk, ``KeyboardInterrupt``).
* :func:`write_keeping` -- writes a result; if that fails after the work (a full disk, a
  folder removed meanwhile), writes it to a fallback file in a private temporary folder
  and says where, so that the result of a long run is not lost.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from ismpc_edu.core.exceptions import ParameterError


def check_writable(path: str | os.PathLike[str], what: str = "output file") -> Path:
    """Check, before any work, that ``path`` can be written; return it as a Path.

    A probe file is created (exclusively, with a random name) in the destination folder
    and removed at once, so a read-only file system, a missing permission or a full
    inode table is found now, not after the run.

    Raises
    ------
    ParameterError
        Naming the path and what is wrong with it.
    """
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise ParameterError(f"{what} {str(p)!r} is a directory")
    if not folder.is_dir():
        raise ParameterError(f"{what} {str(p)!r}: directory {str(folder)!r} does not exist")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=f".{p.name}.", suffix=".probe")
    except OSError as exc:
        raise ParameterError(f"{what} {str(p)!r} cannot be written: directory "
                             f"{str(folder)!r}: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(probe)
    if p.exists() and not os.access(p, os.W_OK):
        raise ParameterError(f"{what} {str(p)!r} exists and is read-only")
    return p


def _umask() -> int:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _final_mode(p: Path) -> int:
    """The mode the written file gets: the replaced file's, else what ``open`` would give
    a new file (0666 less the umask; ``mkstemp`` itself creates 0600)."""
    try:
        st = os.stat(p, follow_symlinks=False)
        if not os.path.islink(p):
            return st.st_mode & 0o777
    except OSError:
        pass
    return 0o666 & ~_umask()


def _temporary(p: Path) -> tuple[int, Path]:
    """A new temporary file beside ``p`` (hidden, random name, same suffix, the mode of
    :func:`_final_mode`)."""
    fd, tmp = tempfile.mkstemp(dir=p.parent if str(p.parent) else ".",
                               prefix=f".{p.name}.", suffix=f".tmp{p.suffix}")
    try:
        os.fchmod(fd, _final_mode(p))
    except OSError:
        pass
    return fd, Path(tmp)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield the path of a new, empty temporary file beside ``path``; when the block ends
    without an exception it replaces ``path``, otherwise it is removed.

    For writers that want a file name (``numpy.savez``, ``DataFrame.to_csv``): the name
    ends in the destination's suffix, and the file already exists, created by this
    process with ``O_EXCL``.
    """
    p = Path(path)
    fd, tmp = _temporary(p)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_file(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """Yield a binary file object on a temporary file beside ``path`` (see
    :func:`atomic_path`); the data is flushed to disk before it replaces ``path``."""
    p = Path(path)
    fd, tmp = _temporary(p)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_json(path: str | os.PathLike[str], data: object) -> Path:
    """Write ``data`` as indented JSON (a committed measurement file) through
    :func:`atomic_file`: an interrupted run leaves the old file whole."""
    with atomic_file(path) as fh:
        fh.write((json.dumps(data, indent=1) + "\n").encode("utf-8"))
    return Path(path)


def fallback_path(path: str | os.PathLike[str]) -> Path:
    """Where a result goes when ``path`` cannot be written: the same file name in a new
    private folder (mode 0700) under the system's temporary directory."""
    folder = Path(tempfile.mkdtemp(prefix="ismpc-edu-kept-"))
    return folder / Path(path).name


@dataclass(frozen=True)
class Written:
    """Where a result was written: ``path``, and ``problem`` (the error that kept it from
    the requested path; ``None`` when the requested path was written)."""

    path: Path
    requested: Path
    problem: str | None = None

    @property
    def kept_elsewhere(self) -> bool:
        return self.problem is not None

    def message(self) -> str:
        """One line for the user about a fallback (empty when there was none)."""
        if self.problem is None:
            return ""
        return (f"could not write {str(self.requested)!r} ({self.problem}); the result is "
                f"kept in {str(self.path)!r}")


def write_keeping(path: str | os.PathLike[str], write: Callable[[Path], None]) -> Written:
    """Write a result with ``write(temporary_path)`` atomically to ``path``; if that fails
    with an :class:`OSError`, write it to :func:`fallback_path` instead.

    Raises
    ------
    OSError
        Only if the fallback cannot be written either.
    """
    p = Path(path)
    try:
        with atomic_path(p) as tmp:
            write(tmp)
        return Written(p, p)
    except OSError as exc:
        problem = exc.strerror or str(exc)
    other = fallback_path(p)
    with atomic_path(other) as tmp:
        write(tmp)
    return Written(other, p, problem)
