"""Helpers for tests that start a driver process and watch its workers (Linux: process states from /proc)."""

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
needs_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads process states from /proc")


def alive(pid: int) -> bool:
    """Whether a process runs (a zombie, ended but not yet reaped by its new parent, does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def wait_for(condition: Callable[[], bool], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out after {timeout} s waiting for {what}"
        time.sleep(0.1)


def _default_sigint() -> None:
    # a shell without job control starts background jobs with SIGINT ignored, and children inherit that, so a
    # suite started with `&` would give a driver that Ctrl-C cannot reach: start it as a terminal would
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_driver(argv: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), *sys.path])}
    return subprocess.Popen([sys.executable, *argv], cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, preexec_fn=_default_sigint)  # fmt: skip


def spawned_workers(pid: int) -> list[int]:
    """The worker processes that ``pid`` started with multiprocessing's "spawn" (not its resource tracker)."""
    children = [int(p) for p in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    return [c for c in children if "spawn_main" in Path(f"/proc/{c}/cmdline").read_text()]


def has_loaded(pid: int, library: str) -> bool:
    """Whether the process has mapped a shared library whose file name contains ``library``."""
    return library in Path(f"/proc/{pid}/maps").read_text()
