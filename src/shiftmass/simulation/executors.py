"""Where campaign batches run: in this process, in local worker processes, or on a Dask cluster.

Every executor maps a picklable module-level function over argument tuples and yields
``(position, result)`` pairs in *completion* order; callers that need a deterministic order sort by
position (the campaign writes each batch under its own number, so order never matters). At most
``2 × workers`` tasks are in flight, so results waiting to be collected never pile up in memory.
The function must be pure (its result depends on its arguments only): then a task recomputed after a
worker dies, or computed by a different executor, gives the same bits.
"""

from __future__ import annotations

import importlib.util
import logging
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager

EXECUTORS = ("serial", "processes", "dask")
DASK_TASK_RETRIES = 2  # re-runs of a task that raised (worker deaths are re-scheduled by Dask itself)
IN_FLIGHT_PER_WORKER = 2
FORKSERVER_PRELOAD = "shiftmass.simulation.worker_preload"  # imported once by the forkserver (see that module)
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
ORPHAN_CHECK_PERIOD = 0.5  # s between checks by a local worker that the process that started it is alive
SCHEDULER_TIMEOUT = 10.0  # s to connect to an existing Dask scheduler before giving up


class SchedulerUnreachable(ValueError):
    """The Dask scheduler given by address cannot be reached (the message names the address)."""


def check_scheduler_reachable(address: str, timeout: float = SCHEDULER_TIMEOUT) -> None:
    """Open (and close) a TCP connection to a ``tcp://host:port`` / ``tls://host:port`` / ``host:port``
    scheduler address: a refused or timed-out connection raises :class:`SchedulerUnreachable` at once,
    before anything is written or started. Other protocols are left to Dask."""
    import socket
    from urllib.parse import urlsplit

    protocol, _, rest = address.rpartition("://")
    if protocol not in ("", "tcp", "tls"):
        return
    try:
        parts = urlsplit(f"//{rest}")
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not host or port is None:
        raise SchedulerUnreachable(f"--scheduler {address!r}: expected an address like tcp://HOST:PORT "
                                   "(e.g. tcp://127.0.0.1:8786)")
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as exc:
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise SchedulerUnreachable(f"cannot reach the Dask scheduler at {address} ({reason}, waited at most "
                                   f"{timeout:g} s); start it (`dask scheduler`), check the address, or use "
                                   "--executor processes") from None


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS reports it)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _worker_count(workers: int | None) -> int:
    if workers is None:
        return available_cores()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers = {workers!r}: expected an integer ≥ 1")
    return workers


class SerialExecutor:
    """Runs every task in this process, in order.

    ``local_files`` tells callers whether the tasks see this process's file system (true for every
    executor here except a Dask cluster given by address), so tasks may write their results to disk
    themselves instead of sending them back.
    """

    name = "serial"
    workers = 1
    local_files = True

    def imap_unordered(self, function: Callable, arguments: Iterable[tuple]) -> Iterator[tuple[int, object]]:
        for position, args in enumerate(arguments):
            yield position, function(*args)

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


@contextmanager
def _single_threaded_libraries():
    """Environment of worker processes started inside: one BLAS/OpenMP thread each (the pool already puts one
    process on each core; threaded BLAS on top only oversubscribes them: the HWM14 evaluation of a track
    takes 3× longer on a loaded 2-core machine). Settings the user made win; this process is unaffected."""
    saved = {name: os.environ.get(name) for name in THREAD_VARIABLES}
    for name in THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


_LIVE_POOLS: set = set()
"""Process executors of this process that are not closed yet (for :func:`terminate_all`)."""


def terminate_all() -> None:
    """Stop the worker processes of every open process executor at once (an interrupted campaign), and the
    forkserver they fork from."""
    for executor in list(_LIVE_POOLS):
        executor.terminate()


def _stop_forkserver() -> None:
    """Kill the forkserver this process started. It leaves by itself once this process is gone, but only when
    it is waiting for requests: one still importing and warming the package (:data:`FORKSERVER_PRELOAD`, a
    few seconds) would outlive an interrupted campaign by that long. multiprocessing has no public way to
    stop it, so its recorded pid is used."""
    from multiprocessing import forkserver

    server = forkserver._forkserver
    pid = getattr(server, "_forkserver_pid", None)
    if not pid:
        return
    try:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    except (ProcessLookupError, ChildProcessError):
        pass
    # forget it as ensure_running() does for a dead server, so a later pool starts a new one
    if server._forkserver_alive_fd is not None:
        os.close(server._forkserver_alive_fd)
    server._forkserver_alive_fd = server._forkserver_address = server._forkserver_pid = None


def _die_with_parent() -> None:
    """Ask the kernel to kill this process when its parent dies (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``).
    The parent of a worker is the forkserver, which exits as soon as the process that started it is gone,
    so a worker never outlives the campaign's process — even one busy in compiled code, where a watching
    thread cannot run."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        return


def _worker_setup(owner_pid: int) -> None:
    """Worker initializer: leave Ctrl-C and SIGHUP to the process that started the pool (it stops the
    campaign and terminates the workers), and end this worker when that process is gone (killed with
    SIGKILL, say) instead of computing tasks nobody will collect."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    _die_with_parent()
    try:
        os.kill(owner_pid, 0)
    except (ProcessLookupError, PermissionError):  # gone before the request above took effect
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(ORPHAN_CHECK_PERIOD)
            try:
                os.kill(owner_pid, 0)
            except ProcessLookupError:
                os._exit(1)
            except PermissionError:  # the pid now belongs to another user's process: ours is gone
                os._exit(1)

    threading.Thread(target=watch, name="shiftmass-orphan-watch", daemon=True).start()


def start_forkserver() -> None:
    """Start the forkserver the local worker processes fork from (Linux; elsewhere nothing), if it is not
    running: it imports and warms the package (:data:`FORKSERVER_PRELOAD`, ≈ 1 s) in the background while
    this process goes on, so a caller that knows it will need workers can start it before its own set-up.
    Returns at once; the first worker waits for the server to be ready. The server ends with this process."""
    if not sys.platform.startswith("linux"):
        return
    from multiprocessing import forkserver

    with _single_threaded_libraries():  # inherited by the forkserver, hence by every worker
        multiprocessing.get_context("forkserver").set_forkserver_preload([FORKSERVER_PRELOAD])
        forkserver.ensure_running()


class ProcessExecutor(SerialExecutor):
    """A pool of ``workers`` local processes (default: all cores) started by forkserver (spawn off Linux).

    Neither start method copies this process's threads or state, so it is safe under a running progress
    display. The pool starts on first use and stays warm until :meth:`close`; the forkserver imports and
    warms the package once (:data:`FORKSERVER_PRELOAD`) and every worker forks from it, keeping its
    per-scenario set-up between tasks.
    Workers ignore Ctrl-C (this process handles it) and exit by themselves if this process dies.
    """

    name = "processes"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = _worker_count(workers)
        self._pool = None
        self._inline_single_task = workers is None  # an explicit worker count is honoured even for one task
        self._terminated = False
        _LIVE_POOLS.add(self)

    @property
    def pool(self) -> ProcessPoolExecutor:
        """The worker pool, started on first use and kept (warm) until :meth:`close`."""
        if self._pool is None:
            method = "forkserver" if sys.platform.startswith("linux") else "spawn"
            context = multiprocessing.get_context(method)
            if method == "forkserver":  # workers fork from a server that imported and warmed the package once
                start_forkserver()
            with _single_threaded_libraries():  # inherited by each spawned worker
                self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=context,
                                                 initializer=_worker_setup, initargs=(os.getpid(),))
        return self._pool

    def imap_unordered(self, function: Callable, arguments: Iterable[tuple]) -> Iterator[tuple[int, object]]:
        """As :class:`SerialExecutor`. Without an explicit worker count, a single task (a sized ``arguments``
        of length 1) on a pool not started yet runs in this process: starting workers (each imports the
        package) would cost more than the task, and the result is the same bits."""
        if (self._inline_single_task and self._pool is None and hasattr(arguments, "__len__")
                and len(arguments) == 1):
            yield from SerialExecutor.imap_unordered(self, function, arguments)
            return
        pool = self.pool
        queued = enumerate(arguments)
        pending = {}

        def submit_next() -> None:
            for position, args in queued:
                pending[pool.submit(function, *args)] = position
                return

        try:  # submitting starts the workers, which waits for the forkserver: a signal may arrive there too
            for _ in range(IN_FLIGHT_PER_WORKER * self.workers):
                submit_next()
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in sorted(done, key=pending.__getitem__):
                    position = pending.pop(future)
                    submit_next()
                    yield position, future.result()
        except BaseException:  # an error, a signal or an abandoned iteration: nobody will collect the rest
            self.terminate()
            raise

    def terminate(self) -> None:
        """Stop the worker processes now (SIGTERM, then SIGKILL after 2 s) and the forkserver; the running tasks
        are lost."""
        self._terminated = True
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        for process in processes:
            if process.is_alive():
                process.terminate()
        deadline = time.monotonic() + 2.0
        for process in processes:
            process.join(timeout=max(0.0, deadline - time.monotonic()))
            if process.is_alive():
                process.kill()
                process.join(timeout=1.0)
        manager = getattr(self._pool, "_executor_manager_thread", None)
        if manager is not None and manager.is_alive():  # let it fail the lost tasks before anything cancels them
            manager.join(timeout=2.0)
        if self._pool is not None:
            _stop_forkserver()

    def close(self) -> None:
        _LIVE_POOLS.discard(self)
        if self._pool is not None:
            self._pool.shutdown(wait=not self._terminated, cancel_futures=True)


class DaskExecutor(SerialExecutor):
    """Tasks on a Dask distributed cluster: an existing one (``scheduler`` address) or a ``LocalCluster``
    of ``workers`` single-threaded worker processes on the loopback interface, closed with the executor.

    A worker that dies mid-task has its tasks re-scheduled on the others (the LocalCluster's nanny also
    restarts it); a task that raises is retried :data:`DASK_TASK_RETRIES` times. Workers of an existing
    cluster need the same shiftmass (and numpy/numba) as this process.
    """

    name = "dask"

    def __init__(self, workers: int | None = None, scheduler: str | None = None, quiet: bool = False) -> None:
        from distributed import Client, LocalCluster

        level = logging.ERROR if quiet else logging.WARNING
        logging.getLogger("distributed").setLevel(level)
        self._cluster = None
        if scheduler:
            check_scheduler_reachable(scheduler)
            try:
                self._client = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
            except (OSError, TimeoutError) as exc:
                raise SchedulerUnreachable(f"cannot connect to the Dask scheduler at {scheduler} within "
                                           f"{SCHEDULER_TIMEOUT:g} s ({exc}); start it (`dask scheduler`), check "
                                           "the address, or use --executor processes") from None
            self.local_files = False  # the workers may run on other machines
        else:
            self._cluster = LocalCluster(n_workers=_worker_count(workers), threads_per_worker=1, processes=True,
                                         host="127.0.0.1", dashboard_address=None, silence_logs=level)
            self._client = Client(self._cluster)
        self.workers = max(1, sum(info["nthreads"] for info in self._client.scheduler_info()["workers"].values()))

    @property
    def client(self):
        """The ``distributed.Client`` (for inspection and fault-injection tests)."""
        return self._client

    def imap_unordered(self, function: Callable, arguments: Iterable[tuple]) -> Iterator[tuple[int, object]]:
        from distributed import as_completed

        queued = enumerate(arguments)
        positions = {}
        completed = as_completed()

        def submit_next() -> None:
            for position, args in queued:
                future = self._client.submit(function, *args, pure=False, retries=DASK_TASK_RETRIES)
                positions[future.key] = position
                completed.add(future)
                return

        for _ in range(IN_FLIGHT_PER_WORKER * self.workers):
            submit_next()
        try:
            for future in completed:
                result = future.result()
                position = positions.pop(future.key)
                future.release()
                submit_next()
                yield position, result
        finally:
            completed.clear()

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(kind: str = "processes", workers: int | None = None, scheduler: str | None = None,
                  quiet: bool = False, check_only: bool = False) -> SerialExecutor | None:
    """The executor named ``kind`` (one of :data:`EXECUTORS`); ``check_only`` validates the settings
    without starting anything (returns None)."""
    if kind not in EXECUTORS:
        raise ValueError(f"executor = {kind!r}: expected one of {', '.join(EXECUTORS)}")
    if scheduler and kind != "dask":
        raise ValueError(f"--scheduler needs --executor dask (got {kind!r})")
    if scheduler and workers is not None:
        raise ValueError("--workers applies to a cluster started here, not to --scheduler ADDRESS")
    if kind == "serial" and workers not in (None, 1):
        raise ValueError(f"workers = {workers!r}: the serial executor has exactly 1")
    _worker_count(workers)
    if kind == "dask" and importlib.util.find_spec("distributed") is None:
        raise ValueError("--executor dask needs dask[distributed] (pip install 'shiftmass[distributed]')")
    if check_only:
        if scheduler:
            check_scheduler_reachable(scheduler)
        return None
    if kind == "serial":
        return SerialExecutor()
    if kind == "processes":
        return ProcessExecutor(workers)
    return DaskExecutor(workers, scheduler, quiet)
