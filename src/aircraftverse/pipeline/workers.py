"""Where design evaluations run: in this process, in a spawn pool, or on Dask (a LocalCluster or a scheduler's
address). One description for ``build`` and the search's evaluator."""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context

from ..errors import AircraftVerseError

__all__ = ["Workers", "check_scheduler", "check_workers"]

def check_workers(workers: int, scheduler: str) -> None:
    """Refuse a worker count below 1 or a scheduler that is not ``local``, ``processes`` or ``tcp://HOST:PORT``
    (the options of ``build`` and ``optimize``), before any work."""
    if not (scheduler in ("local", "processes") or scheduler.startswith("tcp://")):
        raise AircraftVerseError(f"--scheduler must be local, processes or tcp://HOST:PORT, got {scheduler!r}")
    if workers < 1:
        raise AircraftVerseError(f"--workers must be at least 1, got {workers}")


def check_scheduler(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast when a Dask scheduler ``tcp://HOST:PORT`` does not answer."""
    import socket
    from urllib.parse import urlsplit

    parts = urlsplit(address)
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not host or not port:
        raise AircraftVerseError(f"--scheduler: expected tcp://HOST:PORT, got {address!r}")
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            pass
    except OSError as err:
        raise AircraftVerseError(f"--scheduler: cannot reach the Dask scheduler at {address} "
                                 f"({err.strerror or err}); nothing was built") from None


#: how long a stopped pool's workers get to end after SIGTERM before they are killed
_TERMINATE_GRACE_S = 5.0


def _leave_interrupts_to_the_parent() -> None:
    """Pool worker initializer: Ctrl-C reaches the whole process group, but only the main process acts on it
    (it stops the workers: :meth:`Workers.close`), so a worker is never left half-interrupted or orphaned."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _start_worker(warm: Callable | None) -> None:
    """Pool worker initializer: leave Ctrl-C to the parent, then run ``warm`` (a process's one-time costs)."""
    _leave_interrupts_to_the_parent()
    if warm is not None:
        warm()


class Workers:
    """Runs tasks ``fn(*args)`` and yields their results as they finish; a context manager.

    ``scheduler`` is ``local`` (this process when ``workers`` is 1, else a pool of ``workers`` spawned
    processes: OpenCascade deadlocks after fork), ``processes`` (a Dask LocalCluster of ``workers``
    single-threaded processes) or a Dask scheduler address ``tcp://HOST:PORT``. The pool or the Dask
    client starts at the first call that needs it and serves every later call until :meth:`close`.
    """

    def __init__(self, workers: int = 1, scheduler: str = "local", warm: Callable | None = None):
        self.workers = max(1, int(workers))
        self.scheduler = scheduler
        #: run by each local pool worker when it starts (picklable: a module-level function or a partial of one)
        self.warm = warm
        self._pool = None
        self._client = None
        self._cluster = None

    def __enter__(self) -> "Workers":
        return self

    def __exit__(self, exc_type, *exc) -> None:
        self.close(abort=exc_type is not None)

    def map_unordered(self, fn: Callable, tasks: Iterable[tuple]) -> Iterator:
        """``fn(*args)`` for each ``args`` of ``tasks``, in the order they finish (in order when run here)."""
        if self.scheduler != "local":
            yield from self._dask(fn, tasks)
        elif self.workers == 1:
            for args in tasks:
                yield fn(*args)
        else:
            yield from self._local(fn, tasks)

    def _local(self, fn, tasks) -> Iterator:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=get_context("spawn"),
                                             initializer=_start_worker, initargs=(self.warm,))
        it = iter(tasks)
        pending = set()
        for args in it:   # at most two tasks per worker in flight: later ones are submitted as these finish
            pending.add(self._pool.submit(fn, *args))
            if len(pending) >= 2 * self.workers:
                break
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                nxt = next(it, None)
                if nxt is not None:
                    pending.add(self._pool.submit(fn, *nxt))
                yield fut.result()

    def _dask(self, fn, tasks) -> Iterator:
        try:
            from dask.distributed import Client, LocalCluster, as_completed
        except ImportError as err:  # pragma: no cover
            raise AircraftVerseError("the Dask scheduler needs `pip install 'dask[distributed]'`") from err
        if self._client is None:
            if self.scheduler == "processes":
                self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                             dashboard_address=None, silence_logs=40)
                self._client = Client(self._cluster)
            else:
                try:
                    self._client = Client(self.scheduler, timeout=30)
                except OSError as err:
                    raise AircraftVerseError(f"cannot reach the Dask scheduler at {self.scheduler}: {err}") from None
        futures = [self._client.submit(fn, *args, pure=False) for args in tasks]
        for fut in as_completed(futures):
            yield fut.result()
            fut.release()

    def close(self, abort: bool = False) -> None:
        """Shut the pool or the Dask client (and its LocalCluster) down; ``abort`` (an error or Ctrl-C ended
        the run) stops the pool's workers at once instead of letting their tasks finish."""
        if self._pool is not None:
            if abort:
                _terminate(self._pool)
            else:
                self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop a pool's worker processes now and reap them (a design they were writing is dropped whole: the store
    writes each design folder atomically). A second Ctrl-C meanwhile is ignored: they are stopped whatever it does."""
    main = threading.current_thread() is threading.main_thread()
    # ignored, not blocked: a blocked SIGINT is still taken by another thread of this process (the pool's
    # manager thread), whose handler makes the main thread raise KeyboardInterrupt here, and the workers
    # not yet stopped would outlive the build (holding its stderr open)
    before = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        # ProcessPoolExecutor has no public way to stop running tasks before Python 3.14's terminate_workers()
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            proc.terminate()
        for proc in processes:
            proc.join(_TERMINATE_GRACE_S)
            if proc.is_alive():
                proc.kill()
                proc.join()
    finally:
        if main and before is not None:  # None: a handler not set from Python, left as it is
            signal.signal(signal.SIGINT, before)
