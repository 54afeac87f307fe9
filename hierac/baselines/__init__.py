"""The paper's comparison algorithms on the same trees and envs as H-PPO.

Each entry of :data:`BASELINES` is a training function with the signature of :func:`hierac.train` (less
``algo``) that returns a :class:`hierac.agent.BaseAgent`; ``hierac.train(tree, env, algo=name, ...)``
dispatches here.
"""

from __future__ import annotations

from collections.abc import Callable

from hierac.agent import BaseAgent

BASELINES: dict[str, Callable[..., BaseAgent]] = {}

__all__ = ["BASELINES"]
