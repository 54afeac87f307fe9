"""Training progress for people and for TensorBoard: no dependency beyond the standard library and numpy.

:class:`Progress` shows one update's metrics: on a terminal a live one-line bar redrawn in place (at most about
ten times a second); elsewhere (CI logs, files) a plain line every few seconds of wall time and a final one.
:class:`TensorBoardLogger` writes every numeric metric as a scalar, step = env steps, when the optional
``tensorboard`` package is installed (``pip install hierac[tensorboard]``), and does nothing otherwise.

The metrics are those of :func:`hierac.train`'s updates: ``steps``, ``time``, ``sps``, ``episodes``,
``return_mean``, ``success_rate`` (NaN before any episode), ``v_loss``, ``explained_variance`` and per-node
``approx_kl/<node>``, ``entropy/<node>``; missing keys are left out of the line.
"""

from __future__ import annotations

import importlib.util
import math
import numbers
import re
import shutil
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TextIO

import numpy as np

BAR_WIDTH = 24  # characters of the bar on a terminal wide enough for it
REFRESH_S = 0.1  # at most ~10 redraws a second on a terminal
LOG_EVERY_S = 5.0  # seconds of wall time between plain lines off a terminal


def _duration(seconds: float) -> str:
    """``1:02:03`` or ``2:03``; ``?`` when unknown."""
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    minutes, secs = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


def _number(value: Any, spec: str) -> str:
    """``value`` formatted with ``spec``, or ``-`` when missing or NaN (no episode has finished yet)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        width = re.sub(r"^[<>^]?(\d*).*$", r"\1", spec)  # keep the column's width in plain lines
        return format("-", f">{width}") if width else "-"
    return format(int(value) if spec.endswith("d") else value, spec)


def eta_seconds(metrics: Mapping[str, Any], total_steps: int) -> float:
    """Seconds left at the run's average rate so far (NaN before the rate is known)."""
    sps = metrics.get("sps") or 0.0
    if not sps > 0:
        return math.nan
    return max(0, total_steps - int(metrics.get("steps", 0))) / sps


def format_line(metrics: Mapping[str, Any], total_steps: int) -> str:
    """The plain one-line summary of one update, as printed off a terminal."""
    steps = int(metrics.get("steps", 0))
    parts = [f"steps {steps:>9,d}/{total_steps:,d} ({steps / max(total_steps, 1):>4.0%})"]
    for key, label, spec in (
        ("sps", "sps", ">6,.0f"),
        ("episodes", "episodes", ">6d"),
        ("return_mean", "return", ">8.3f"),
        ("success_rate", "success", ">6.1%"),
        ("v_loss", "v_loss", ".3g"),
        ("explained_variance", "expl_var", ".2f"),
    ):
        if key in metrics:
            parts.append(f"{label} {_number(metrics[key], spec)}")
    kls = [v for k, v in metrics.items() if k.startswith("approx_kl/") and isinstance(v, float) and math.isfinite(v)]
    if kls:
        parts.append(f"max_kl {max(kls):.3g}")
    parts.append(f"ETA {_duration(eta_seconds(metrics, total_steps))}")
    return "  ".join(parts)


def format_bar(metrics: Mapping[str, Any], total_steps: int, width: int) -> str:
    """The live terminal line: bar, steps/total, steps/s, success rate, return and ETA, fitted to ``width``."""
    steps = int(metrics.get("steps", 0))
    frac = min(1.0, steps / max(total_steps, 1))
    stats = (
        f" {steps:,d}/{total_steps:,d}  {_number(metrics.get('sps'), ',.0f')} steps/s  "
        f"success {_number(metrics.get('success_rate'), '.1%')}  return {_number(metrics.get('return_mean'), '.3g')}  "
        f"ETA {_duration(eta_seconds(metrics, total_steps))}"
    )
    bar_width = min(BAR_WIDTH, width - len(stats) - 8)
    if bar_width < 5:  # too narrow for a bar: the numbers matter more
        return f"{frac:4.0%}{stats}"[: max(width - 1, 1)]
    filled = int(frac * bar_width)
    return f"{frac:4.0%} |{'#' * filled}{'.' * (bar_width - filled)}|{stats}"[: max(width - 1, 1)]


class Progress:
    """Reports training progress to ``stream``: a live bar on a terminal, plain periodic lines otherwise.

    Args:
        total_steps: the env steps the run will reach (for the bar and the ETA).
        verbose: 0 silent, 1 (default) progress.
        stream: where to write; None (default) is ``sys.stderr`` at the time of the call.
        refresh: minimum seconds between two redraws of the terminal bar.
        log_every: seconds of wall time between two plain lines off a terminal.
        clock: the time source (seconds), for tests.

    Example::

        progress = Progress(200_000)
        for metrics in updates:
            progress.update(metrics)
        progress.close()
    """

    def __init__(
        self,
        total_steps: int,
        verbose: int = 1,
        stream: TextIO | None = None,
        *,
        refresh: float = REFRESH_S,
        log_every: float = LOG_EVERY_S,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.total_steps = int(total_steps)
        self.verbose = verbose
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = refresh if self.tty else log_every
        self.clock = clock
        self._last_shown = clock()
        self._last: Mapping[str, Any] | None = None  # latest metrics
        self._shown: Mapping[str, Any] | None = None  # latest metrics written out
        self._width = 0  # length of the bar on screen, to blank it when the new one is shorter
        self._closed = False

    def update(self, metrics: Mapping[str, Any]) -> None:
        """Take one update's metrics; draw them if the last drawing is old enough or the run is complete."""
        if not self.verbose or self._closed:
            return
        self._last = metrics
        now = self.clock()
        if now - self._last_shown >= self.interval or int(metrics.get("steps", 0)) >= self.total_steps:
            self._last_shown = now
            self._show(metrics)

    def close(self) -> None:
        """Show the latest metrics if they have not been, and end the bar's line. Safe to call twice."""
        if not self.verbose or self._closed:
            return
        self._closed = True
        if self._last is not None and self._last is not self._shown:
            self._show(self._last)
        if self.tty and self._shown is not None:
            self.stream.write("\n")
            self.stream.flush()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _show(self, metrics: Mapping[str, Any]) -> None:
        self._shown = metrics
        if self.tty:
            line = format_bar(metrics, self.total_steps, shutil.get_terminal_size().columns)
            self.stream.write("\r" + line.ljust(self._width))  # blank the rest of a longer previous line
            self._width = len(line)
        else:
            self.stream.write(format_line(metrics, self.total_steps) + "\n")
        self.stream.flush()


_noted_missing_tensorboard = False


def tensorboard_available() -> bool:
    """Whether the optional ``tensorboard`` package is installed (``pip install hierac[tensorboard]``)."""
    return importlib.util.find_spec("tensorboard") is not None


class TensorBoardLogger:
    """Writes every numeric metric of each update to TensorBoard event files in ``log_dir``.

    Uses ``torch.utils.tensorboard.SummaryWriter`` when the ``tensorboard`` package is installed; otherwise
    every call is a no-op and a one-time note says how to install it (unless ``verbose=0``). Tags are the
    metric names, so per-node metrics (``approx_kl/<node>``) share a TensorBoard section.

    Args:
        log_dir: folder for the event files (created if needed).
        verbose: 0 suppresses the note about a missing tensorboard.
        flush_secs: how often pending events reach the disk (TensorBoard shows them from then on).

    Example::

        logger = TensorBoardLogger("runs/moving/tensorboard")
        logger.log(metrics, step=metrics["steps"])
        logger.close()   # then: tensorboard --logdir runs
    """

    def __init__(self, log_dir: str | Path, verbose: int = 1, flush_secs: int = 10):
        global _noted_missing_tensorboard
        self.log_dir = Path(log_dir)
        self.writer = None
        if tensorboard_available():
            from torch.utils.tensorboard import SummaryWriter

            self.writer = SummaryWriter(log_dir=str(self.log_dir), flush_secs=flush_secs)
        elif verbose and not _noted_missing_tensorboard:
            _noted_missing_tensorboard = True
            print(
                "note: tensorboard is not installed, so no TensorBoard logs are written "
                "(pip install 'hierac[tensorboard]'); metrics.csv has the same numbers",
                file=sys.stderr,
            )

    @property
    def enabled(self) -> bool:
        """Whether events are being written."""
        return self.writer is not None

    def log(self, metrics: Mapping[str, Any], step: int | None = None) -> None:
        """Write each int or float metric at ``step`` (default: ``metrics["steps"]``, the env steps)."""
        if self.writer is None:
            return
        step = int(metrics["steps"] if step is None else step)
        for key, value in metrics.items():
            if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)) and key != "steps":
                self.writer.add_scalar(key, value, global_step=step)

    def close(self) -> None:
        """Flush and close the event file."""
        if self.writer is not None:
            self.writer.close()
            self.writer = None

    def __enter__(self) -> TensorBoardLogger:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
