"""Shared by the gym-hybrid fixture tests (Moving-v0, Sliding-v0): how the fixtures were recorded, their start
states and actions.

Fixtures ``fixtures/moving.npz`` and ``fixtures/sliding.npz`` were recorded from thomashirtz/gym-hybrid at
commit 2256181 (``gym_hybrid/environments.py``: ``MovingEnv``, ``SlidingEnv``; ``agents.py``), run under python
3.11 with numpy 2 and gymnasium 1.x standing in for the old ``gym`` package (``Env``, ``seeding``; its spaces
unused). Procedure: build the env, ``seed(seed)``, ``reset()``; then per step, with
``numpy.random.default_rng(100 + seed)``, with probability p the action of :func:`hierac_envs.moving.heuristic`
on the observation (on Sliding it brakes to a standstill before it turns), else a random one (ACCELERATE with
probability q, else TURN or BRAKE; the parameter ``uniform(-0.05, 1.05)`` for ACCELERATE and ``uniform(-1.05,
1.05)`` for TURN, rounded to float32, so some are clipped), passed as gym-hybrid's two parameters; a reset after
each terminal step and after 150 steps, before gym-hybrid's time limit (a step later than these envs'). Runs
0-3: seeds 0-3, (p, q) = (0, 0.6), (0.95, 0.6), (1, 0.6), (0, 0.8), 400, 300, 301 and 300 rows. Recorded per row,
besides :mod:`replay`'s fields: at each reset a ``start`` row, gym-hybrid's start state (agent x, y, heading,
target x, y), which is set on the env after its own reset, since its seeding draws the start differently (5
uniforms to gym-hybrid's 6).
"""

import math
from collections.abc import Callable

import gymnasium as gym
import numpy as np

from hierac_envs.moving import BRAKE


def action(index: int, param: np.ndarray) -> tuple[int, np.ndarray]:
    """A row's action in the env's format: BRAKE takes no parameter."""
    return index, (param if index != BRAKE else param[:0]).astype(np.float32)


def placer(record: dict[str, np.ndarray]) -> Callable[[gym.Env], None]:
    """Puts the env into the run's next recorded start state, one reset after another."""
    starts = iter(record["start"][record["reset"].astype(bool)])

    def place(env: gym.Env) -> None:
        x, y, theta, tx, ty = next(starts)
        base = env.unwrapped
        base._x, base._y, base._theta, base._target_x, base._target_y = x, y, theta, tx, ty
        base._distance = math.hypot(x - tx, y - ty)
        if hasattr(base, "_phi"):  # Sliding: at a standstill the motion follows the heading
            base._phi = theta

    return place
