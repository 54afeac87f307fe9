"""Sweeps as cells: the shared runner of the results table, the suites and the studies.

A :class:`Cell` is one unit of a sweep: ``fn(**kwargs)`` trains and evaluates one thing and returns a
JSON-able dict, stored as ``<out>/cells/<part>/.../<last part>.json`` the moment it finishes (by the driver,
atomically, so on a cluster only the driver's disk holds results). :func:`run_cells` skips the cells whose
file exists, so a killed sweep resumes where it stopped.

Backends (the standard library only, unless Ray is asked for):

- a local process pool, the default: ``jobs`` worker processes started with "spawn" (a forked child of a
  process that has already run torch can hang), each running one cell at a time;
- Ray (``ray=True``: the cluster of ``RAY_ADDRESS``, else the latest one started on this machine, else a new
  local instance; or ``ray="HOST:PORT"``): each cell is a Ray task asking for one CPU.

A cell whose function raises, or whose worker dies (killed, out of memory, a crash in native code), runs again,
up to ``retries`` more times (default :data:`RETRIES`, so two attempts in all); a cell that fails every attempt
is never dropped: once every other cell has run, :class:`CellsFailed` names it with each attempt's error.
Ctrl-C (SIGINT) or SIGTERM stops the driver and its workers; a pool worker whose driver was killed outright
(SIGKILL) sees its parent's end and exits.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import multiprocessing
import os
import shlex
import signal
import sys
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any, Literal

from hierac.errors import CellsFailed

RETRIES = 1  # extra attempts for a cell whose function raised or whose worker died
PR_SET_PDEATHSIG = 1  # prctl(2) option: the signal a process gets when its parent ends (Linux)
RAY_HINT = 'running cells on Ray needs Ray: pip install "hierac[ray]"'


@dataclass(frozen=True)
class Cell:
    """One cell: ``fn(**kwargs)`` returns a JSON-able dict, stored under ``cells/`` as ``parts`` name it.

    ``fn`` must be importable by name (a module-level function) and ``kwargs`` picklable, since both travel
    to a worker process or a Ray worker.
    """

    parts: tuple[str, ...]
    fn: Callable[..., dict[str, Any]]
    kwargs: Mapping[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        """``part/part/...``, as in the progress lines and errors."""
        return "/".join(self.parts)

    def path(self, out: str | Path) -> Path:
        """The cell's JSON file in the sweep folder ``out``."""
        *folders, last = self.parts
        return Path(out, "cells", *folders, f"{last}.json")


def load_results(out: str | Path) -> list[dict[str, Any]]:
    """Every finished cell stored in the sweep folder ``out`` (also those of earlier invocations)."""
    return [json.loads(p.read_text()) for p in sorted(Path(out, "cells").rglob("*.json"))]


def command_line(program: str, argv: Sequence[str] | None = None) -> str:
    """``program`` and its arguments (``sys.argv[1:]`` unless given), quoted so that a shell reads them back as
    they were given (a ``--set`` JSON object stays one argument): the command a report says wrote it."""
    return f"{program} {shlex.join(sys.argv[1:] if argv is None else argv)}".strip()


def add_arguments(parser: argparse.ArgumentParser, jobs: int = 1) -> None:
    """``--jobs N``, ``--ray [ADDRESS]`` and ``--retries N`` for a command that runs cells."""
    parser.add_argument("--jobs", type=int, default=jobs, help=f"cells run in parallel processes (default {jobs})")
    parser.add_argument("--ray", nargs="?", const=True, default=False, metavar="ADDRESS",
                        help="run the cells as Ray tasks: on the cluster at ADDRESS, or without it on RAY_ADDRESS's, "
                             "the latest one started here, or a new local instance")  # fmt: skip
    parser.add_argument("--retries", type=int, default=RETRIES,
                        help=f"attempts after the first for a cell that fails (default {RETRIES})")  # fmt: skip


def options(args: argparse.Namespace) -> dict[str, Any]:
    """The keyword arguments of :func:`run_cells` from the options of :func:`add_arguments`."""
    return {"jobs": args.jobs, "ray": args.ray, "retries": args.retries}


def run_cells(
    cells: Sequence[Cell],
    out: str | Path,
    *,
    jobs: int = 1,
    ray: bool | str = False,
    retries: int = RETRIES,
    describe: Callable[[dict[str, Any]], str] | None = None,
) -> list[dict[str, Any]]:
    """Run the cells not yet stored in ``out``, each written when it finishes; return every cell's result.

    Args:
        cells: the sweep; cells whose JSON file exists are skipped (and their stored result returned).
        out: the sweep folder; results go to ``<out>/cells/``.
        jobs: worker processes of the local pool (ignored with ``ray``).
        ray: False for the local pool; True or a cluster address to run every cell as a Ray task.
        retries: attempts after the first for a cell that raised or whose worker died.
        describe: a one-line summary of a finished cell's result for its progress line.

    Returns:
        The results, in the order of ``cells``.

    Raises:
        CellsFailed: some cells failed every attempt (raised after all the others have run).
    """
    if jobs < 1 or retries < 0:
        raise ValueError(f"run_cells: jobs must be >= 1 and retries >= 0, not jobs={jobs}, retries={retries}")
    if len({c.name for c in cells}) < len(cells):
        raise ValueError("run_cells: two cells have the same name (parts); each needs its own file")
    pending = [c for c in cells if not c.path(out).exists()]
    print(f"{len(cells)} cells, {len(cells) - len(pending)} already done, {len(pending)} to run", flush=True)
    if pending:
        try:
            with open_backend(jobs, ray) as backend:
                failures = _drive(backend, pending, Path(out), retries, describe)
        except KeyboardInterrupt:
            print(f"\ninterrupted: finished cells are kept in {out}; the same command resumes", flush=True)
            raise
        if failures:
            raise CellsFailed(failures)
    return [json.loads(c.path(out).read_text()) for c in cells]


@contextmanager
def open_backend(jobs: int = 1, ray: bool | str = False) -> Iterator[_PoolBackend | _RayBackend]:
    """Workers for cells, for callers that decide what to run next from what has finished (``hierac tune``).

    The backend has ``slots`` (cells it runs at once; Ray: no limit), ``submit(cell) -> handle`` and
    ``results()``, which blocks until some cells have ended and returns ``(handle, ok, text)`` for each: the
    result's JSON text, or the error. Leaving the block stops whatever still runs; SIGTERM leaves it too."""
    with _sigterm_exits(), _RayBackend(ray) if ray else _PoolBackend(jobs) as backend:
        yield backend


def _drive(backend: _PoolBackend | _RayBackend, pending: list[Cell], out: Path, retries: int,
           describe: Callable[[dict[str, Any]], str] | None) -> dict[str, list[str]]:  # fmt: skip
    """Feed the backend, store each result as it comes, retry failures; return the cells that failed for good."""
    queue = deque(pending)
    running: dict[Any, Cell] = {}  # backend handle -> its cell
    errors: dict[str, list[str]] = {}
    failures: dict[str, list[str]] = {}
    start, done = time.perf_counter(), 0
    while queue or running:
        while queue and len(running) < backend.slots:
            cell = queue.popleft()
            running[backend.submit(cell)] = cell
        for handle, ok, value in backend.results():
            cell = running.pop(handle)
            if ok:
                _write_text(cell.path(out), value)
                done += 1
                elapsed = time.perf_counter() - start
                eta = elapsed / done * (len(pending) - done - len(failures))
                summary = f": {describe(json.loads(value))}" if describe else ""
                print(f"[{done}/{len(pending)}] {cell.name}{summary}; elapsed {elapsed / 60:.1f} min, "
                      f"eta {eta / 60:.1f} min", flush=True)  # fmt: skip
                continue
            errors.setdefault(cell.name, []).append(value)
            tries = len(errors[cell.name])
            print(f"{cell.name}: attempt {tries} failed: {value.strip().splitlines()[-1]}", flush=True)
            if tries <= retries:
                queue.append(cell)
            else:
                failures[cell.name] = errors[cell.name]
    return failures


def _write_text(path: Path, text: str) -> None:
    """Write atomically: a reader (or a resumed sweep) never sees half a cell."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _call(fn: Callable[..., dict[str, Any]], kwargs: dict[str, Any]) -> tuple[bool, str]:
    """Run one cell where it is executed: ``(True, its result as JSON)`` or ``(False, the traceback)``.

    The result is serialised here, so that a result that JSON cannot hold fails as the cell's own error."""
    try:
        return True, json.dumps(fn(**kwargs), allow_nan=True)
    except Exception:
        return False, traceback.format_exc()


@contextmanager
def _sigterm_exits() -> Iterator[None]:
    """Turn SIGTERM into SystemExit while cells run, so that the backend's cleanup stops the workers."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def _exit(signum: int, frame: Any) -> None:
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, _exit)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _exit_with(sentinel: int) -> None:
    """Wait for the driver process to end, then end this worker at once (even mid-cell)."""
    wait([sentinel])
    os._exit(1)


def _end_with_driver() -> None:
    """Make this worker end when its driver does, even if the driver was killed outright (SIGKILL).

    A thread waits for the driver's end; on Linux the kernel's parent-death signal does it too, since the
    thread needs the GIL, which a long import or native call holds for seconds."""
    parent = multiprocessing.parent_process()
    if parent is None:
        return
    threading.Thread(target=_exit_with, args=(parent.sentinel,), daemon=True).start()
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() != parent.pid:  # the driver ended before the line above
            os._exit(1)


def _serve(conn: Connection) -> None:
    """A pool worker's loop: run the cells the driver sends until it sends None or ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole process group: the driver handles it
    _end_with_driver()
    try:
        while (task := conn.recv()) is not None:
            conn.send(_call(*task))
    except (EOFError, BrokenPipeError):  # the driver is gone
        pass


class _PoolBackend:
    """``jobs`` spawned worker processes, each running one cell at a time; a worker that dies is replaced."""

    def __init__(self, jobs: int):
        self.slots = jobs
        self._context = multiprocessing.get_context("spawn")
        self._idle: list[tuple[multiprocessing.process.BaseProcess, Connection]] = []
        self._busy: dict[int, tuple[multiprocessing.process.BaseProcess, Connection]] = {}
        self._next = 0

    def __enter__(self) -> _PoolBackend:
        return self

    def submit(self, cell: Cell) -> int:
        if self._idle:
            process, conn = self._idle.pop()
        else:
            process, conn = self._start()
        conn.send((cell.fn, dict(cell.kwargs)))
        self._next += 1
        self._busy[self._next] = process, conn
        return self._next

    def _start(self) -> tuple[multiprocessing.process.BaseProcess, Connection]:
        conn, child = self._context.Pipe()
        process = self._context.Process(target=_serve, args=(child,), daemon=True, name=f"cell-worker-{self._next}")
        # one thread per cell, as Ray gives a task of one CPU: jobs processes do not oversubscribe the cores,
        # and numpy's BLAS sums in the same order as on Ray, so a cell's result is the same to the last bit
        threads = os.environ.get("OMP_NUM_THREADS")
        os.environ["OMP_NUM_THREADS"] = threads or "1"
        try:
            process.start()
        finally:
            if threads is None:
                del os.environ["OMP_NUM_THREADS"]
        child.close()
        return process, conn

    def results(self) -> list[tuple[int, bool, str]]:
        """Block until some busy workers answer or die; their cells' outcomes."""
        ready = set(wait([w for p, c in self._busy.values() for w in (c, p.sentinel)]))
        outcomes = []
        for handle, (process, conn) in list(self._busy.items()):
            if conn in ready or process.sentinel in ready:
                outcome = self._receive(process, conn)
                del self._busy[handle]
                outcomes.append((handle, *outcome))
        return outcomes

    def _receive(self, process: multiprocessing.process.BaseProcess, conn: Connection) -> tuple[bool, str]:
        try:
            outcome = conn.recv()
        except (EOFError, ConnectionResetError):
            process.join(5)
            conn.close()
            return False, f"the worker process died (exit code {process.exitcode})\n"
        self._idle.append((process, conn))
        return outcome

    def __exit__(self, *exc: object) -> None:
        workers = self._idle + list(self._busy.values())
        for process, conn in workers:
            if exc[0] is None:
                with suppress(OSError):  # a worker that died idle is joined below all the same
                    conn.send(None)
            else:  # interrupted or failed: stop the cells still running
                process.terminate()
        for process, conn in workers:
            process.join(10)
            if process.is_alive():
                process.kill()
                process.join()
            conn.close()


class _RayBackend:
    """Every cell as a Ray task of one CPU; Ray queues what the cluster cannot run yet."""

    slots = float("inf")

    def __init__(self, address: Literal[True] | str):
        try:
            import ray
        except ImportError as exc:
            raise ImportError(RAY_HINT) from exc
        self._ray = ray
        self._address = None if address is True else address
        self._remote = ray.remote(num_cpus=1, max_retries=0)(_call)  # retries are run_cells' own
        self._refs: set[Any] = set()
        self._owns = False

    def __enter__(self) -> _RayBackend:
        if not self._ray.is_initialized():
            self._ray.init(address=self._address, include_dashboard=False)
            self._owns = True
        return self

    def submit(self, cell: Cell) -> Any:
        ref = self._remote.remote(cell.fn, dict(cell.kwargs))
        self._refs.add(ref)
        return ref

    def results(self) -> list[tuple[Any, bool, str]]:
        ready, _ = self._ray.wait(list(self._refs), num_returns=1)
        outcomes = []
        for ref in ready:
            self._refs.discard(ref)
            try:
                outcomes.append((ref, *self._ray.get(ref)))
            except self._ray.exceptions.RayError as exc:  # the worker or its node died
                outcomes.append((ref, False, f"{type(exc).__name__}: {exc}\n"))
        return outcomes

    def __exit__(self, *exc: object) -> None:
        for ref in self._refs:  # interrupted or failed: stop the cells still running
            self._ray.cancel(ref, force=True)
        if self._owns:
            self._ray.shutdown()
