"""Where the Dask tasks of a sweep run: the embedded LocalCluster, or a cluster's address.

* :func:`local_cluster`: ``n`` single-threaded worker processes, **on the loopback
  interface only** (the scheduler, the workers, their nannies and the scheduler's HTTP
  server all bind ``127.0.0.1``: nothing of the cluster is reachable from the network),
  with its local directory (the workers' scratch folders) in a private temporary folder
  (``mkdtemp``, mode 0700) removed when the cluster closes; folders left by a killed
  sweep are removed by the next one. A cluster meant to be reached from other machines
  (workers elsewhere, a shared dashboard) is started by hand and given as an address.
* :func:`connect`: a :class:`distributed.Client` on an embedded cluster, on a given
  address (answering in at most :data:`CONNECT_TIMEOUT_S` seconds, in one line, when
  nobody answers there), or the Client given.
"""

from __future__ import annotations

import contextlib
import logging
import os
import shutil
import tempfile
import weakref
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.sweep.budget import bounded_workers

#: The interface every server of the embedded cluster binds.
LOOPBACK = "127.0.0.1"
#: Seconds to wait for a scheduler address to answer.
CONNECT_TIMEOUT_S = 5.0
#: Prefix of the embedded cluster's private folders (then the driver's pid).
SCRATCH_PREFIX = "ismpc-edu-dask-"
#: Address schemes a scheduler may be given with.
SCHEMES = ("tcp://", "tls://", "inproc://", "ucx://")

#: Dask settings of the embedded cluster: no statistical profiler in the workers (it
#: samples every 10 ms under the GIL; only a dashboard shows it) and slower bookkeeping
#: ticks (event-loop check 20 ms -> 200 ms, system monitor 0.5 s -> 2 s, the nanny's
#: memory check 0.1 s -> 1 s): an idle 1-worker cluster then burns about a third of the
#: CPU it burns with Dask's defaults, CPU that a loaded machine takes from the runs.
QUIET = {"distributed.worker.profile.enabled": False,
         "distributed.admin.tick.interval": "200ms",
         "distributed.admin.system-monitor.interval": "2s",
         "distributed.worker.memory.monitor-interval": "1s"}


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_scratch(root: str | os.PathLike[str] | None = None) -> list[Path]:
    """Remove the private folders of embedded clusters whose driver process is gone
    (killed with ``kill -9``): only folders of this user, never through a symlink."""
    base = Path(root or tempfile.gettempdir())
    gone = []
    for d in base.glob(f"{SCRATCH_PREFIX}*"):
        pid_text = d.name[len(SCRATCH_PREFIX):].split("-", 1)[0]
        try:
            st = d.lstat()
            pid = int(pid_text)
        except (OSError, ValueError):
            continue
        if d.is_symlink() or not d.is_dir() or st.st_uid != os.getuid() or _alive(pid):
            continue
        shutil.rmtree(d, ignore_errors=True)
        gone.append(d)
    return gone


def scratch_folder() -> Path:
    """A new private folder for an embedded cluster's local directory."""
    remove_stale_scratch()
    return Path(tempfile.mkdtemp(prefix=f"{SCRATCH_PREFIX}{os.getpid()}-"))


def local_cluster(n_workers: int) -> Any:
    """The embedded cluster: ``n_workers`` single-threaded worker processes on the
    loopback interface, no dashboard (the scheduler's HTTP server, for health and
    metrics, on a free loopback port: never 8787), the :data:`QUIET` settings, and a
    private local directory removed at :meth:`close` (or when the object is collected)."""
    import dask
    from distributed import LocalCluster

    scratch = scratch_folder()
    try:
        with dask.config.set({**QUIET, "temporary-directory": str(scratch)}):
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1,
                                   processes=True, host=LOOPBACK,
                                   dashboard_address=f"{LOOPBACK}:0",
                                   scheduler_kwargs={"dashboard": False},
                                   local_directory=str(scratch),
                                   silence_logs=logging.ERROR)
    except BaseException:
        shutil.rmtree(scratch, ignore_errors=True)
        raise
    cleanup = weakref.finalize(cluster, shutil.rmtree, str(scratch), ignore_errors=True)
    close = cluster.close

    def close_and_clean(*args: Any, **kwargs: Any) -> Any:
        try:
            return close(*args, **kwargs)
        finally:
            cleanup()

    cluster.close = close_and_clean
    cluster.scratch_folder = scratch
    return cluster


def _client(address: str) -> Any:
    """A Client on ``address``; a ParameterError in one line if nobody answers there."""
    from distributed import Client

    try:
        return Client(address, set_as_default=False, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError) as exc:
        first = (str(exc).strip().splitlines() or [""])[0]
        raise ParameterError(
            f"no Dask scheduler answers at {address!r} (waited {CONNECT_TIMEOUT_S:g} s: "
            f"{type(exc).__name__}{': ' + first if first else ''}); start one (dask "
            f"scheduler) or leave --scheduler out for a local cluster") from None


@contextlib.contextmanager
def connect(scheduler: Any = None, workers: int | None = None) -> Iterator[Any]:
    """A :class:`distributed.Client`: to ``scheduler`` (an address or a Client), or to an
    embedded LocalCluster of ``workers`` processes (lowered to
    :data:`~ismpc_edu.sweep.budget.WORKERS_PER_CORE` per core, with a warning) that is
    closed afterwards."""
    from distributed import Client

    if scheduler is not None and not isinstance(scheduler, str):
        if isinstance(scheduler, Client):
            yield scheduler
            return
        raise ParameterError(f"scheduler must be an address, 'serial' or a Client, "
                             f"got {scheduler!r}")
    if isinstance(scheduler, str):
        if not scheduler.startswith(SCHEMES):
            raise ParameterError(
                f"scheduler must be an address like tcp://host:8786 or 'serial', "
                f"got {scheduler!r}")
        with _client(scheduler) as client:
            yield client
        return
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= 1024):
        raise ParameterError(f"workers must be an integer in [1, 1024], got {workers!r}")
    n, note = bounded_workers(workers)
    if note:
        import warnings

        warnings.warn(note, RuntimeWarning, stacklevel=3)
    cluster = local_cluster(n)
    try:
        with Client(cluster, set_as_default=False) as client:
            yield client
    finally:
        cluster.close()
