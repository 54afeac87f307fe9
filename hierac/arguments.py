"""Checks of the numbers a user passes to the API (budgets, counts, seeds, rates), where they enter, with an
error that names the argument and what was expected. This module knows nothing of torch."""

from __future__ import annotations

import math
from numbers import Integral, Real
from pathlib import Path
from typing import Any


def _integer(value: Any) -> int | None:
    """``value`` as an int if it is a whole number (``1e6`` included, ``True`` and strings not), else None."""
    if isinstance(value, bool) or not isinstance(value, Real):
        return None
    if isinstance(value, Integral):
        return int(value)
    return int(float(value)) if math.isfinite(value) and float(value).is_integer() else None


def count(name: str, value: Any, minimum: int = 1) -> int:
    """A whole number of at least ``minimum`` (steps, episodes, envs, updates).

    Raises:
        ValueError: naming ``name``, what was expected and what was given.
    """
    number = _integer(value)
    if number is None or number < minimum:
        raise ValueError(f"{name} must be a whole number >= {minimum}, got {value!r}")
    return number


def seed(name: str, value: Any) -> int | None:
    """None, or a whole number >= 0 (what numpy's and torch's generators take).

    Raises:
        ValueError: naming ``name`` and what was given.
    """
    if value is None:
        return None
    number = _integer(value)
    if number is None or number < 0:
        raise ValueError(f"{name} must be None or a whole number >= 0, got {value!r}")
    return number


def fraction(name: str, value: Any) -> float | None:
    """None, or a number in [0, 1] (a success rate to stop at).

    Raises:
        ValueError: naming ``name`` and what was given.
    """
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, Real) or not 0.0 <= float(value) <= 1.0:
        raise ValueError(f"{name} must be None or a number in [0, 1], e.g. 0.95, got {value!r}")
    return float(value)


def resume_folder(resume: Any, run_dir: Any) -> Any:
    """The run folder to resume: ``resume`` itself (a path), ``run_dir`` for ``resume=True``, None for None or
    False.

    Raises:
        ValueError: ``resume=True`` without a ``run_dir``, or a ``run_dir`` other than the folder resumed (a
            resumed run goes on in its own folder).
    """
    if resume is None or resume is False:
        return None
    if resume is True:
        if run_dir is None:
            raise ValueError("resume=True continues the run in run_dir: pass run_dir=<its folder> (or resume=<it>)")
        return run_dir
    if run_dir is not None and Path(run_dir).resolve() != Path(resume).resolve():
        raise ValueError(
            f"run_dir {str(run_dir)!r} and resume {str(resume)!r} are different folders: a resumed run goes on "
            "in its own folder; pass one of them"
        )
    return resume
