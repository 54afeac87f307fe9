"""hierac: hybrid actor-critic RL (H-PPO) for parameterized and hierarchical action spaces.

import hierac
tree = hierac.load_tree("moving")  # a bundled tree; or a YAML path, YAML text or a dict
agent = hierac.train(tree, "hierac_envs/Moving-v0", total_steps=200_000, seed=0)
print(agent.evaluate("hierac_envs/Moving-v0", episodes=100))
"""

from hierac.agent import AGENTS, Agent, BaseAgent, load_agent, register_agent
from hierac.bundled import bundled_trees
from hierac.config import PAPER_HIDDEN_SIZES, HPPOConfig, load_config
from hierac.errors import (
    ActionMaskError,
    MissingDependency,
    NonFiniteError,
    ObservationSpaceError,
    ResumeMismatch,
    SeamWarning,
    TreeError,
    TreeSpaceMismatch,
)
from hierac.heads import HEADS, Head, register_head
from hierac.hppo import compute_gae
from hierac.inference import infer_tree
from hierac.policy import HybridActorCritic
from hierac.spaces import CODECS, Codec, make_codec
from hierac.train import Trainer, train
from hierac.tree import ActionTree, ContinuousNode, DiscreteNode, ProductNode, load_tree

__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    """``hierac.tune`` loads on first use, so that ``import hierac`` needs neither Optuna nor Ray."""
    if name == "tune":
        from hierac.tuning import tune

        return tune
    raise AttributeError(f"module 'hierac' has no attribute {name!r}")


__all__ = [
    "AGENTS",
    "CODECS",
    "HEADS",
    "PAPER_HIDDEN_SIZES",
    "ActionMaskError",
    "ActionTree",
    "Agent",
    "BaseAgent",
    "Codec",
    "ContinuousNode",
    "DiscreteNode",
    "HPPOConfig",
    "Head",
    "HybridActorCritic",
    "MissingDependency",
    "NonFiniteError",
    "ObservationSpaceError",
    "ResumeMismatch",
    "ProductNode",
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
    "register_head",
    "train",
    "tune",
]
