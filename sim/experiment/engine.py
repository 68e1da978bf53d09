"""Where jobs run: a pool of local worker processes (the default) or a Ray cluster (``--engine ray``).

Both engines take a job (:func:`sim.experiment.jobs.run_job`'s dict), give each a wall-time limit, and hand back
``(job, result)`` pairs as jobs finish. A job that outlives its limit is killed and comes back as ``hung``; a worker
that dies under a job comes back as ``crashed``; either way the engine replaces the worker and goes on.
"""

from __future__ import annotations

import contextlib
import importlib
import multiprocessing
import multiprocessing.connection
import os
import signal
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from sim.silence import silenced

Job = Mapping[str, Any]
Result = dict[str, Any]


class Engine(Protocol):
    capacity: int
    """How many jobs may run at once."""

    def submit(self, job: Job) -> None:
        """Start ``job`` (only while fewer than ``capacity`` are running)."""

    def running(self) -> int:
        """Jobs started and not yet returned."""

    def wait(self) -> list[tuple[Job, Result]]:
        """Block until at least one running job has finished (or was killed); return those."""

    def close(self) -> None:
        """Stop every worker (running jobs are abandoned)."""


def _crashed(why: str) -> Result:
    return {"success": False, "class": "crashed", "why": why}


def _hung(limit: float) -> Result:
    return {"success": False, "class": "hung", "why": f"still running after the wall limit of {limit:g} s; killed",
            "wall": limit}


# ------------------------------------------------------------------------------------------------ local


JOB_FUNCTION = "sim.experiment.jobs:run_job"


def _load(target: str) -> Any:
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def _worker_main(conn: multiprocessing.connection.Connection, target: str) -> None:
    """A worker process: run jobs from ``conn`` with ``target`` (``module:function``) until it closes (Ctrl-C is
    the parent's to handle)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)  # results travel over the pipe; what libraries print (pybullet's banner) would only
    os.close(devnull)    # scribble over the parent's progress bar
    run_job = _load(target)

    while True:
        try:
            job = conn.recv()
        except EOFError:
            return
        if job is None:
            return
        conn.send(run_job(job))


@dataclass
class _Slot:
    process: Any
    conn: multiprocessing.connection.Connection
    job: Job | None = None
    deadline: float = 0.0


class LocalEngine:
    """``jobs`` worker processes on this machine (started with ``spawn``: nothing of the parent leaks in).

    ``target`` is the job function as ``module:function`` (the experiment's :func:`~sim.experiment.jobs.run_job`).
    """

    def __init__(self, jobs: int | None = None, wall_seconds: float = 600.0, target: str = JOB_FUNCTION) -> None:
        self.capacity = max(1, jobs or os.cpu_count() or 1)
        self.target = target
        self.wall_seconds = wall_seconds
        self._context = multiprocessing.get_context("spawn")
        self._slots: list[_Slot] = []

    def _start(self) -> _Slot:
        parent, child = self._context.Pipe()
        process = self._context.Process(target=_worker_main, args=(child, self.target), daemon=True, name="wrc-experiment")
        process.start()
        child.close()
        slot = _Slot(process, parent)
        self._slots.append(slot)
        return slot

    def running(self) -> int:
        return sum(1 for s in self._slots if s.job is not None)

    def submit(self, job: Job) -> None:
        slot = next((s for s in self._slots if s.job is None), None)
        if slot is None:
            if len(self._slots) >= self.capacity:
                raise RuntimeError("every worker is busy; wait() for one first")
            slot = self._start()
        slot.job, slot.deadline = job, time.monotonic() + self.wall_seconds
        slot.conn.send(dict(job))

    def _replace(self, slot: _Slot) -> None:
        if slot.process.is_alive():
            slot.process.kill()
        slot.process.join(timeout=5)
        slot.conn.close()
        self._slots.remove(slot)

    def wait(self) -> list[tuple[Job, Result]]:
        busy = [s for s in self._slots if s.job is not None]
        if not busy:
            return []
        while True:
            timeout = max(0.0, min(s.deadline for s in busy) - time.monotonic())
            ready = multiprocessing.connection.wait([s.conn for s in busy] + [s.process.sentinel for s in busy],
                                                    timeout=timeout)
            done: list[tuple[Job, Result]] = []
            for slot in busy:
                job = slot.job
                assert job is not None
                if slot.conn in ready:
                    try:
                        result = slot.conn.recv()
                    except (EOFError, OSError):
                        code = slot.process.exitcode
                        slot.process.join(timeout=5)
                        result = _crashed(f"the worker process died (exit code {slot.process.exitcode or code})")
                        self._replace(slot)
                    else:
                        slot.job = None
                    done.append((job, result))
                elif slot.process.sentinel in ready:
                    slot.process.join(timeout=5)
                    done.append((job, _crashed(f"the worker process died (exit code {slot.process.exitcode})")))
                    self._replace(slot)
                elif time.monotonic() >= slot.deadline:
                    done.append((job, _hung(self.wall_seconds)))
                    self._replace(slot)
            if done:
                return done

    def close(self) -> None:
        for slot in list(self._slots):
            try:
                if slot.job is None:
                    slot.conn.send(None)
            except (OSError, BrokenPipeError):
                pass
        for slot in list(self._slots):
            slot.process.join(timeout=2 if slot.job is None else 0)
            self._replace(slot)


# ------------------------------------------------------------------------------------------------ Ray


ADDRESS_SECONDS = 5.0
"""How long ``--address HOST:PORT`` may take to accept a connection before it is refused (Ray itself retries for
minutes, printing a warning every few seconds)."""


def check_address(address: str) -> None:
    """Raise ``ValueError`` (one line, naming the address) unless ``address`` is ``auto`` or a ``HOST:PORT`` or
    ``ray://HOST:PORT`` that accepts a connection within :data:`ADDRESS_SECONDS`."""
    import socket

    if address == "auto":
        return
    hint = "start one with `ray start --head`, or give the address it printed (HOST:PORT, ray://HOST:PORT or auto)"
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"--address {address!r}: expected HOST:PORT, ray://HOST:PORT or auto")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=ADDRESS_SECONDS).close()
    except OSError as err:
        reason = err.strerror or str(err) or type(err).__name__
        raise ValueError(f"--address {address}: no Ray cluster answers there ({reason}); {hint}") from err


class RayEngine:
    """One Ray task per job, on the cluster at ``address`` (None: start a local Ray instance for this run).

    Needs the ``cluster`` extra (``pip install 'wrc-executive[cluster]'``) on every node, and the project's files at
    the same paths there (the experiment folder on a shared file system, for the recordings and run logs).
    """

    def __init__(self, address: str | None = None, jobs: int | None = None, wall_seconds: float = 600.0,
                 target: str = JOB_FUNCTION) -> None:
        try:
            import ray
        except ImportError as err:
            raise ValueError("--engine ray needs Ray: pip install 'wrc-executive[cluster]'") from err
        self._ray = ray
        self._started = not ray.is_initialized()
        if self._started:
            if address is not None:
                check_address(address)
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                      "configure_logging": False}
            if address is None and jobs:
                kwargs["num_cpus"] = jobs
            try:
                # Ray's core warns on every failed attempt to reach a cluster; a local instance is started as is
                with silenced() if address is not None else contextlib.nullcontext():
                    ray.init(address=address, **kwargs)
            except (ConnectionError, RuntimeError, TimeoutError) as err:
                where = f"--address {address}" if address is not None else "a local Ray instance"
                first = (str(err).strip().splitlines() or [type(err).__name__])[0]
                raise ValueError(f"{where}: cannot connect to Ray: {first}") from err
        self._remote = ray.remote(num_cpus=1, max_retries=0)(_load(target))
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.capacity = max(1, jobs or cpus)
        self.wall_seconds = wall_seconds
        self._pending: dict[Any, tuple[Job, float]] = {}

    def running(self) -> int:
        return len(self._pending)

    def submit(self, job: Job) -> None:
        ref = self._remote.remote(dict(job))
        self._pending[ref] = (job, time.monotonic() + self.wall_seconds)

    def wait(self) -> list[tuple[Job, Result]]:
        ray = self._ray
        if not self._pending:
            return []
        while True:
            timeout = max(0.05, min(d for _, d in self._pending.values()) - time.monotonic())
            ready, _ = ray.wait(list(self._pending), num_returns=1, timeout=timeout)
            done: list[tuple[Job, Result]] = []
            for ref in ready:
                job, _ = self._pending.pop(ref)
                try:
                    result = ray.get(ref)
                except ray.exceptions.RayError as err:
                    result = _crashed(f"the Ray task failed: {type(err).__name__}: {str(err)[:300]}")
                done.append((job, result))
            now = time.monotonic()
            for ref, (job, deadline) in list(self._pending.items()):
                if now >= deadline:
                    ray.cancel(ref, force=True)
                    del self._pending[ref]
                    done.append((job, _hung(self.wall_seconds)))
            if done:
                return done

    def close(self) -> None:
        for ref in list(self._pending):
            self._ray.cancel(ref, force=True)
        self._pending.clear()
        if self._started:
            self._ray.shutdown()


def make_engine(name: str, *, jobs: int | None, wall_seconds: float, address: str | None = None) -> Engine:
    if name == "local":
        if address is not None:
            raise ValueError("--address is for --engine ray")
        return LocalEngine(jobs, wall_seconds)
    if name == "ray":
        return RayEngine(address, jobs, wall_seconds)
    raise ValueError(f"unknown engine {name!r}; known: local, ray")
