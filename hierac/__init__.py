"""hierac: hybrid actor-critic RL (H-PPO) for parameterized and hierarchical action spaces.

import hierac
tree = hierac.load_tree("moving")  # a bundled tree; or a YAML path, YAML text or a dict
agent = hierac.train(tree, "hierac_envs/Moving-v0", total_steps=200_000, seed=0)
print(agent.evaluate("hierac_envs/Moving-v0", episodes=100))

The names below load on first use (PEP 562), so ``import hierac.tree`` and the other torch-free modules
do not import torch or the trainers, and ``import hierac`` needs neither Optuna nor Ray.
"""

import typing as _typing
from importlib import import_module as _import_module

if _typing.TYPE_CHECKING:  # what type checkers and editors see; at run time __getattr__ imports these on first use
    from hierac.agent import Agent, BaseAgent, register_agent
    from hierac.api import AGENTS, load_agent, train
    from hierac.bundled import bundled_trees
    from hierac.config import PAPER_HIDDEN_SIZES, HPPOConfig, load_config
    from hierac.errors import (
        ActionMaskError,
        EnvOutputError,
        MissingDependency,
        NonFiniteError,
        ObservationSpaceError,
        ResumeMismatch,
        SeamWarning,
        TreeError,
        TreeSpaceMismatch,
    )
    from hierac.hppo import compute_gae
    from hierac.inference import infer_tree
    from hierac.policy import HybridActorCritic
    from hierac.spaces import CODECS, Codec, make_codec
    from hierac.trainer import Trainer
    from hierac.tree import ActionTree, ContinuousNode, DiscreteNode, ProductNode, load_tree
    from hierac.tuning import tune

__version__ = "0.1.0"

_MODULES = {
    "hierac.agent": ["Agent", "BaseAgent", "register_agent"],
    "hierac.api": ["AGENTS", "load_agent", "train"],
    "hierac.bundled": ["bundled_trees"],
    "hierac.config": ["PAPER_HIDDEN_SIZES", "HPPOConfig", "load_config"],
    "hierac.errors": [
        "ActionMaskError",
        "EnvOutputError",
        "MissingDependency",
        "NonFiniteError",
        "ObservationSpaceError",
        "ResumeMismatch",
        "SeamWarning",
        "TreeError",
        "TreeSpaceMismatch",
    ],
    "hierac.hppo": ["compute_gae"],
    "hierac.inference": ["infer_tree"],
    "hierac.policy": ["HybridActorCritic"],
    "hierac.spaces": ["CODECS", "Codec", "make_codec"],
    "hierac.trainer": ["Trainer"],
    "hierac.tree": ["ActionTree", "ContinuousNode", "DiscreteNode", "ProductNode", "load_tree"],
    "hierac.tuning": ["tune"],
}
_WHERE = {name: module for module, names in _MODULES.items() for name in names}

__all__ = [
    "AGENTS",
    "CODECS",
    "PAPER_HIDDEN_SIZES",
    "ActionMaskError",
    "ActionTree",
    "Agent",
    "BaseAgent",
    "Codec",
    "ContinuousNode",
    "DiscreteNode",
    "EnvOutputError",
    "HPPOConfig",
    "HybridActorCritic",
    "MissingDependency",
    "NonFiniteError",
    "ObservationSpaceError",
    "ProductNode",
    "ResumeMismatch",
    "SeamWarning",
    "Trainer",
    "TreeError",
    "TreeSpaceMismatch",
    "bundled_trees",
    "compute_gae",
    "infer_tree",
    "load_agent",
    "load_config",
    "load_tree",
    "make_codec",
    "register_agent",
    "train",
    "tune",
]


def __getattr__(name: str) -> object:
    if name not in _WHERE:
        raise AttributeError(f"module 'hierac' has no attribute {name!r}")
    value = getattr(_import_module(_WHERE[name]), name)
    globals()[name] = value  # later lookups find it directly
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
