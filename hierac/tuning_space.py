"""Search spaces of ``hierac tune``: which :class:`~hierac.HPPOConfig` fields a trial sets, and to what.

A space maps config fields to what a trial may take, in YAML or as a dict:

    learning_rate: {low: 1.0e-4, high: 3.0e-3, log: true}   # a float, sampled on a log scale
    n_epochs: {low: 2, high: 10}                             # two ints: an int
    hidden_sizes: {choices: [[64, 64], [128, 128]]}          # one of these values
    ent_coef: {choices: [0.0, 0.01, {action: 0.01}]}         # any value the field takes

(YAML reads ``1e-4`` as text: write ``1.0e-4``.) :data:`DEFAULT_SPACE` is the space when none is given; it
holds every default of :class:`~hierac.HPPOConfig`, so the first trial can be the defaults themselves.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from hierac.config import HPPOConfig

DEFAULT_SPACE_YAML = """\
learning_rate: {low: 1.0e-4, high: 3.0e-3, log: true}
n_steps: {choices: [64, 128, 256]}
n_epochs: {low: 2, high: 10}
gamma: {choices: [0.95, 0.98, 0.99, 0.995]}
gae_lambda: {choices: [0.9, 0.95, 0.98]}
clip_coef: {choices: [0.1, 0.2, 0.3]}
ent_coef: {choices: [0.0, 0.001, 0.003, 0.01, 0.03]}
anneal_ent: {choices: [false, true]}
init_log_std: {low: -1.0, high: 0.0}
norm_reward: {choices: [false, true]}
hidden_sizes: {choices: [[64, 64], [128, 128], [256, 256]]}
"""
DEFAULT_SPACE: dict[str, Any] = yaml.safe_load(DEFAULT_SPACE_YAML)
PRIMITIVES = (bool, int, float, str, type(None))  # what Optuna stores as a categorical choice


@dataclass(frozen=True)
class Param:
    """One field of a space: a range (``low``, ``high``, ``log``; ints if both bounds are) or ``choices``."""

    name: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    choices: tuple[Any, ...] = ()

    @property
    def integer(self) -> bool:
        return isinstance(self.low, int) and isinstance(self.high, int)

    def contains(self, value: Any) -> bool:
        """Whether a trial can take ``value``."""
        if self.choices:
            return value in self.choices
        numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
        return numeric and self.low <= value <= self.high and (not self.integer or float(value).is_integer())


def _param(name: str, spec: Any) -> Param:
    where = f"search space: {name}"
    if name not in HPPOConfig.model_fields:
        raise ValueError(f"{where}: not an HPPOConfig field; known: {sorted(HPPOConfig.model_fields)}")
    if not isinstance(spec, Mapping) or set(spec) not in ({"choices"}, {"low", "high"}, {"low", "high", "log"}):
        expected = "{choices: [...]} or {low: ..., high: ..., log: true|false}"
        raise ValueError(f"{where}: expected {expected}, got {spec!r}")
    if "choices" in spec:
        if not isinstance(spec["choices"], list) or not spec["choices"]:
            raise ValueError(f"{where}: choices must be a non-empty list, got {spec['choices']!r}")
        return Param(name, choices=tuple(_frozen(c) for c in spec["choices"]))
    low, high, log = spec["low"], spec["high"], spec.get("log", False)
    if not all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in (low, high)) or not low < high:
        raise ValueError(f"{where}: low and high must be numbers with low < high, got {low!r} and {high!r}")
    if log is not False and (log is not True or low <= 0):
        raise ValueError(f"{where}: log must be true or false, and true needs low > 0 (got log={log!r}, low={low!r})")
    return Param(name, low, high, log)


def _frozen(value: Any) -> Any:
    """Lists as tuples, so that a choice compares equal to a config's tuple field (hidden_sizes)."""
    return tuple(_frozen(v) for v in value) if isinstance(value, list) else value


def load_space(space: Mapping[str, Any] | str | Path | None) -> list[Param]:
    """The parameters of a space given as a dict, a YAML path, or None (:data:`DEFAULT_SPACE`).

    Raises:
        ValueError: a key that is no HPPOConfig field, or a malformed entry, naming it.
    """
    if space is None:
        space = DEFAULT_SPACE
    elif isinstance(space, (str, Path)):
        path = Path(space)
        if not path.is_file():
            raise FileNotFoundError(f"search space file not found: {path}")
        space = yaml.safe_load(path.read_text())
        if not isinstance(space, Mapping) or not space:
            raise ValueError(f"search space {path}: expected a mapping of HPPOConfig fields, got {space!r}")
    return [_param(name, spec) for name, spec in space.items()]


def _encode(choice: Any) -> Any:
    return choice if isinstance(choice, PRIMITIVES) else json.dumps(choice)


def suggest(trial: Any, space: list[Param]) -> dict[str, Any]:
    """Sample one value per parameter on an Optuna trial; returns config fields."""
    values = {}
    for p in space:
        if p.choices:
            encoded = trial.suggest_categorical(p.name, [_encode(c) for c in p.choices])
            values[p.name] = p.choices[[_encode(c) for c in p.choices].index(encoded)]
        elif p.integer:
            values[p.name] = trial.suggest_int(p.name, p.low, p.high, log=p.log)
        else:
            values[p.name] = trial.suggest_float(p.name, p.low, p.high, log=p.log)
    return values


def base_point(space: list[Param], base: HPPOConfig) -> dict[str, Any]:
    """The Optuna params of the base config's values, for the fields whose value lies in the space."""
    values = {p.name: _frozen(getattr(base, p.name)) for p in space}
    return {p.name: _encode(values[p.name]) for p in space if p.contains(values[p.name])}
