"""The paper's comparison algorithms on the same two-level trees and envs as H-PPO.

Each entry of :data:`BASELINES` is a training function with the signature of :func:`hierac.train` (less
``algo``) that returns a :class:`hierac.agent.BaseAgent`; ``hierac.train(tree, env, algo=name, ...)``
dispatches here:

- ``"dqn"``: Double DQN on the discretised tree (:mod:`hierac.baselines.dqn`, :mod:`~.discretise`);
- ``"pdqn"``: P-DQN (Xiong et al. 2018) and ``"mpdqn"``: MP-DQN (Bester et al. 2019) (:mod:`~.pdqn`);
- ``"paddpg"``: PA-DDPG (Hausknecht and Stone 2016) (:mod:`~.paddpg`).

All four share one off-policy loop (:mod:`~.loop`), replay buffer (:mod:`~.replay`), agent base and learner
parts (:mod:`~.core`); each algorithm adds only its networks, its acting and its update.
"""

from __future__ import annotations

from collections.abc import Callable

from hierac.agent import BaseAgent
from hierac.baselines.config import (
    BaselineConfig,
    DQNConfig,
    MPDQNConfig,
    PADDPGConfig,
    PDQNConfig,
)
from hierac.baselines.discretise import PAPER_GRIDS, DiscreteActions, discretise
from hierac.baselines.dqn import DQNAgent, train_dqn
from hierac.baselines.paddpg import PADDPGAgent, train_paddpg
from hierac.baselines.pdqn import MPDQNAgent, PDQNAgent, train_mpdqn, train_pdqn

BASELINES: dict[str, Callable[..., BaseAgent]] = {
    "dqn": train_dqn,
    "pdqn": train_pdqn,
    "mpdqn": train_mpdqn,
    "paddpg": train_paddpg,
}

CONFIGS: dict[str, type[BaselineConfig]] = {
    "dqn": DQNConfig,
    "pdqn": PDQNConfig,
    "mpdqn": MPDQNConfig,
    "paddpg": PADDPGConfig,
}

__all__ = [
    "BASELINES",
    "CONFIGS",
    "PAPER_GRIDS",
    "BaselineConfig",
    "DQNAgent",
    "DQNConfig",
    "DiscreteActions",
    "MPDQNAgent",
    "MPDQNConfig",
    "PADDPGAgent",
    "PADDPGConfig",
    "PDQNAgent",
    "PDQNConfig",
    "discretise",
]
