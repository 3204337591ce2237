"""Evaluations on a Dask cluster, with per-evaluation timeouts and worker failures turned into failed runs.

The pool keeps at most as many evaluations in flight as the cluster has worker threads. The timeout of an
evaluation runs from when the scheduler first reports it as processing on a worker (checked once per
second), so waiting for a worker, e.g. one that is being restarted, does not count. An evaluation that
overruns is reported as failed and its worker is restarted through its nanny (a running Python task cannot
be interrupted otherwise). A worker that dies mid-evaluation makes Dask rerun the
evaluation elsewhere; after `allowed-failures` deaths Dask gives up (KilledWorker) and it counts as failed.
Results come back in submission order, whatever order they finish in.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import shutil
import signal
import tempfile
import time
import uuid
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

from .config import OptimizeConfigError
from .evaluation import EvaluationOutcome, EvaluationRequest, run_evaluation

log = logging.getLogger("reflexwalk.optimize")

POLL_S = 1.0  # how often the client checks the timeouts while waiting (completions wake it at once)
CONNECT_TIMEOUT_S = 30  # to reach an existing scheduler
CAPACITY_REFRESH_S = 5.0  # how often the number of worker threads is asked again (workers may come and go)


DEFAULT_DASHBOARD = "127.0.0.1:0"
"""The embedded cluster's dashboard: loopback only, a free port. It has no authentication and shows (and lets
anyone who reaches it act on) the cluster, so it is never put on every interface unasked (issue 28)."""


def check_dashboard_address(value: str) -> str:
    """`--dashboard HOST:PORT` (an IPv6 host in brackets), port 0 (any free one) to 65535; UserError if not."""
    host, sep, port = value.rpartition(":")
    if not sep or not host or not port.isdigit() or int(port) > 65535:
        raise OptimizeConfigError(f"--dashboard {value}: expected HOST:PORT, e.g. {DEFAULT_DASHBOARD} (the "
                                  "default) or 0.0.0.0:8787 for every interface")
    return value


def default_worker_count() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, n_workers: int | None = None,
                worker_death_retries: int = 1, dashboard_address: str = DEFAULT_DASHBOARD) -> Iterator[Any]:
    """A `distributed.Client`: connected to `scheduler`, or to an embedded LocalCluster (one process per
    core, one thread per worker, scratch space in a temporary folder that is removed afterwards, its
    dashboard at `dashboard_address`)."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except (OSError, ValueError, TypeError) as exc:
            raise OptimizeConfigError(
                f"--scheduler {scheduler}: cannot connect to a Dask scheduler there ({type(exc).__name__}: {exc})"
            ) from None
        with client:
            yield client
        return
    scratch = tempfile.mkdtemp(prefix="reflexwalk-dask-")
    try:
        # The settings are read when the scheduler and workers start; they are not left in the global config.
        # worker-saturation 1.0: a worker holds one task at a time, so restarting a worker to stop an
        # overrunning evaluation never takes a queued, innocent evaluation down with it.
        with dask.config.set({"distributed.scheduler.allowed-failures": worker_death_retries,
                              "distributed.scheduler.worker-saturation": 1.0,
                              "temporary-directory": scratch}):
            with sigint_blocked():  # the workers started now never see Ctrl-C: the main process stops them
                cluster = LocalCluster(n_workers=n_workers or default_worker_count(), threads_per_worker=1,
                                       processes=True, dashboard_address=dashboard_address,
                                       local_directory=scratch, silence_logs=logging.ERROR)
        with cluster, Client(cluster) as client:
            yield client
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


@contextlib.contextmanager
def sigint_blocked() -> Iterator[None]:
    """SIGINT blocked in this thread while inside: threads and processes started here inherit the mask, so a
    Ctrl-C (sent to the whole process group) reaches only this process, once the block ends; without that each
    Dask worker printed its own KeyboardInterrupt traceback. multiprocessing's resource tracker is started first:
    starting it unblocks SIGINT in the calling thread (resource_tracker.ensure_running), which would undo the
    block for the first cluster of a process."""
    from multiprocessing import resource_tracker

    try:
        resource_tracker.ensure_running()
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    except (AttributeError, OSError, ValueError):
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _processing(dask_scheduler: Any, keys: list[str]) -> list[str]:
    """Runs on the scheduler: the keys whose task is being processed by a worker."""
    return [k for k in keys if (task := dask_scheduler.tasks.get(k)) is not None and task.state == "processing"]


class EvaluationPool:
    def __init__(self, client: Any, timeout_s: float) -> None:
        self.client = client
        self.timeout_s = timeout_s
        self._capacity_value = 1
        self._capacity_time = -math.inf

    def _capacity(self) -> int:
        """Worker threads in the cluster (at least 1), asked from the scheduler every few seconds."""
        now = time.monotonic()
        if now - self._capacity_time > CAPACITY_REFRESH_S:
            workers = self.client.scheduler_info(n_workers=-1).get("workers", {})
            self._capacity_value = max(1, sum(int(info.get("nthreads", 1)) for info in workers.values()))
            self._capacity_time = now
        return self._capacity_value

    def _abandon(self, future: Any) -> None:
        """Give up on an overrunning evaluation: cancel it and restart the worker that runs it."""
        key = future.key
        holders = [addr for addr, keys in self.client.processing().items() if key in keys]
        future.cancel()
        for address in holders:
            try:
                self.client.restart_workers([address], timeout=60)
                log.warning("restarted worker %s to stop an overrunning evaluation", address)
            except Exception as exc:  # noqa: BLE001 - e.g. a worker without nanny; the run goes on
                log.warning("could not restart worker %s (%s); it stays busy until the evaluation ends",
                            address, exc)

    def _started(self, keys: list[str]) -> set[str]:
        """Which of `keys` a worker is processing now (the scheduler knows; one round trip)."""
        return set(self.client.run_on_scheduler(_processing, keys=keys)) if keys else set()

    def map(self, function_path: str, options: Mapping[str, Any],
            requests: Sequence[EvaluationRequest]) -> list[EvaluationOutcome]:
        from distributed import wait

        batch = uuid.uuid4().hex[:8]
        queue = deque(enumerate(requests))
        running: dict[Any, int] = {}
        started: dict[Any, float] = {}  # when the scheduler first reported the evaluation as processing
        results: list[EvaluationOutcome | None] = [None] * len(requests)
        while queue or running:
            capacity = self._capacity()
            while queue and len(running) < capacity:
                index, request = queue.popleft()
                future = self.client.submit(run_evaluation, function_path, options, request,
                                            key=f"evaluation-{batch}-{index}", pure=False)
                running[future] = index
            with contextlib.suppress(TimeoutError):
                wait(list(running), timeout=POLL_S, return_when="FIRST_COMPLETED")
            waiting = [f for f in running if f not in started and not f.done()]
            processing = self._started([f.key for f in waiting])
            now = time.monotonic()
            for future in waiting:
                if future.key in processing:
                    started[future] = now
            for future, index in list(running.items()):
                if future.done():
                    del running[future]
                    results[index] = self._collect(future)
                elif future in started and now - started[future] > self.timeout_s:
                    del running[future]
                    results[index] = EvaluationOutcome(error=f"timed out after {self.timeout_s:g} s",
                                                       wall_time_s=now - started[future])
                    self._abandon(future)
        return [r if r is not None else EvaluationOutcome(error="lost") for r in results]

    @staticmethod
    def _collect(future: Any) -> EvaluationOutcome:
        try:
            return future.result()
        except Exception as exc:  # noqa: BLE001 - KilledWorker, CancelledError, ...: a failed evaluation
            return EvaluationOutcome(error=f"{type(exc).__name__}: {exc}".replace("\n", " "))
