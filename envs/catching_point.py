"""Catching Point (Fan et al., IJCAI 2019): move a constant distance in a direction, or try to catch."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._canvas import (
    ACTION_RGB,
    AGENT_RGB,
    BORDER_RGB,
    HIT_RGB,
    TARGET_RGB,
    TEXT_RGB,
    CanvasRenderMixin,
)

FIELD_HALF = 1.0  # the field is [-FIELD_HALF, FIELD_HALF]^2
MOVE_DISTANCE = 0.1  # MOVE displaces the agent by exactly this much (less only where a wall clips it)
CATCH_RADIUS = 0.08  # CATCH succeeds when the distance to the target is <= this
MAX_CATCH_ATTEMPTS = 10  # failed CATCHes allowed before the episode is lost
MIN_START_DISTANCE = 0.5  # agent and target start at least this far apart
DISTANCE_REWARD_SCALE = 1.0  # shaping: this times the decrease of the distance on a MOVE
CATCH_REWARD = 1.0  # on the successful CATCH
MISS_PENALTY = 0.05  # on every failed CATCH

MOVE, CATCH = 0, 1  # option indices, in the order of action_trees/catching_point.yaml
RENDER_PX_PER_UNIT = 200
FIELD_X = FIELD_Y = (-FIELD_HALF, FIELD_HALF)  # the drawn area
AGENT_DRAW_RADIUS = 0.04
TARGET_DRAW_RADIUS = 0.025


class CatchingPointEnv(CanvasRenderMixin, gym.Env):
    """Catch a static target point within a limited number of attempts.

    ## Description

    The Catching Point task of Fan et al. (IJCAI 2019, "Hybrid Actor-Critic Reinforcement Learning in
    Parameterized Action Space"). An agent and a target point lie in the square field [-1, 1]². Each step
    the agent either moves a constant distance (0.1) in a direction of its choice, or tries to catch the
    target. A catch succeeds only when the agent is within 0.08 of the target; every failed catch uses one
    of 10 attempts. The target does not move.

    ## Action Space

    The nested ``OneOf`` of ``action_trees/catching_point.yaml``; an action is ``(option, parameters)``:

    | Index | Option | Parameters                  | Effect                                           |
    |-------|--------|-----------------------------|--------------------------------------------------|
    | 0     | MOVE   | direction in [-π, π] (rad)  | agent += 0.1·(cos, sin)(direction), then clipped |
    | 1     | CATCH  | none (shape ``(0,)``)       | win if distance ≤ 0.08, else one attempt is used |

    Out-of-range parameters are clipped into their bounds; the index may be a python or a numpy int.

    ## Observation Space

    ``Box(6,)`` float32:

    | Index | Observation                     | Min  | Max |
    |-------|---------------------------------|------|-----|
    | 0     | target x − agent x              | -2   | 2   |
    | 1     | target y − agent y              | -2   | 2   |
    | 2     | distance to the target          | 0    | 3   |
    | 3     | catch attempts left / 10        | 0    | 1   |
    | 4     | agent x                         | -1   | 1   |
    | 5     | agent y                         | -1   | 1   |

    ## Rewards

    Chosen here (the paper does not give them): on a MOVE, ``1.0 · (previous distance − distance)``
    (potential-based shaping, so it cannot change the optimal policy); +1.0 on the successful CATCH;
    −0.05 on every failed CATCH. The constants are ``DISTANCE_REWARD_SCALE``, ``CATCH_REWARD`` and
    ``MISS_PENALTY``.

    ## Starting State

    Agent and target uniform in [-1, 1]², redrawn until they are at least 0.5 apart; 10 attempts left.

    ## Episode End

    Terminated on the successful CATCH (win, ``info["success"] = True``) or when the 10th failed CATCH
    uses the last attempt (loss). Truncated at 50 steps by the registration's ``TimeLimit``.
    Leaving the field is impossible: positions are clipped to it.

    ## Arguments

    ``gymnasium.make("hierac_envs/CatchingPoint-v0", render_mode=None)``; ``render_mode`` is
    ``"rgb_array"`` (a 432x480 frame with the field, the agent and its heading, the catch radius around the
    target and the last action with its parameters) or ``"human"`` (needs pygame).

    ``info`` holds ``success`` (bool), ``attempts_left`` (int) and ``distance`` (float).

    Measured over 200 seeded episodes (``reset(seed=0..199)``, ``action_space.seed(0)``) through
    ``gymnasium.make`` by ``python benchmarks/success_rates.py`` (``--episodes 2000`` for 2000):
    :func:`heuristic` wins 100.0% (12.9 steps on average, 23 at most); a uniformly random policy
    (``action_space.sample()``) wins 0.0% (0.15% over 2000 episodes).

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(self, render_mode: str | None = None) -> None:
        self._setup_rendering(render_mode, "hierac_envs/CatchingPoint-v0", FIELD_X, FIELD_Y, RENDER_PX_PER_UNIT)
        self.action_space = spaces.OneOf(
            (
                spaces.Box(
                    low=np.array([-math.pi], np.float32), high=np.array([math.pi], np.float32), dtype=np.float32
                ),
                spaces.Box(low=0.0, high=0.0, shape=(0,), dtype=np.float32),
            )
        )
        high = np.array([2.0, 2.0, 3.0, 1.0, FIELD_HALF, FIELD_HALF], np.float32)
        low = np.array([-2.0, -2.0, 0.0, 0.0, -FIELD_HALF, -FIELD_HALF], np.float32)
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self._obs = np.zeros(6, np.float32)
        self._agent_x = self._agent_y = self._target_x = self._target_y = 0.0
        self._distance = 0.0
        self._attempts_left = MAX_CATCH_ATTEMPTS
        self._steps = 0
        self._last_action: tuple[int, float] | None = None  # (option, direction) of the last step
        self._last_move_from = (0.0, 0.0)
        self._caught = False

    @property
    def agent_xy(self) -> tuple[float, float]:
        """The agent's position in world coordinates."""
        return self._agent_x, self._agent_y

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        while True:
            ax, ay, tx, ty = self.np_random.uniform(-FIELD_HALF, FIELD_HALF, size=4)
            if math.hypot(tx - ax, ty - ay) >= MIN_START_DISTANCE:
                break
        self._agent_x, self._agent_y, self._target_x, self._target_y = float(ax), float(ay), float(tx), float(ty)
        self._distance = math.hypot(self._target_x - self._agent_x, self._target_y - self._agent_y)
        self._attempts_left = MAX_CATCH_ATTEMPTS
        self._steps = 0
        self._last_action = None
        self._caught = False
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(False)

    def step(self, action: tuple[int, np.ndarray]) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        index, params = action
        index = int(index)
        self._steps += 1
        terminated = success = False
        if index == MOVE:
            direction = min(max(float(params[0]), -math.pi), math.pi)
            self._last_move_from = (self._agent_x, self._agent_y)
            self._agent_x = min(max(self._agent_x + MOVE_DISTANCE * math.cos(direction), -FIELD_HALF), FIELD_HALF)
            self._agent_y = min(max(self._agent_y + MOVE_DISTANCE * math.sin(direction), -FIELD_HALF), FIELD_HALF)
            distance = math.hypot(self._target_x - self._agent_x, self._target_y - self._agent_y)
            reward = DISTANCE_REWARD_SCALE * (self._distance - distance)
            self._distance = distance
            self._last_action = (MOVE, direction)
        elif index == CATCH:
            self._last_action = (CATCH, 0.0)
            if self._distance <= CATCH_RADIUS:
                reward, terminated, success = CATCH_REWARD, True, True
                self._caught = True
            else:
                self._attempts_left -= 1
                reward, terminated = -MISS_PENALTY, self._attempts_left <= 0
        else:
            raise ValueError(f"CatchingPoint-v0: option index must be 0 (MOVE) or 1 (CATCH), got {action[0]!r}")
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, False, self._info(success)

    def _observation(self) -> np.ndarray:
        dx, dy = self._target_x - self._agent_x, self._target_y - self._agent_y
        self._obs[:] = (dx, dy, self._distance, self._attempts_left / MAX_CATCH_ATTEMPTS, self._agent_x, self._agent_y)
        return self._obs.copy()

    def _info(self, success: bool) -> dict[str, Any]:
        return {"success": success, "attempts_left": self._attempts_left, "distance": self._distance}

    def _draw(self) -> np.ndarray:
        canvas = self._field((-FIELD_HALF, -FIELD_HALF), (FIELD_HALF, FIELD_HALF))
        target = (self._target_x, self._target_y)
        canvas.circle(target, CATCH_RADIUS, HIT_RGB if self._caught else TARGET_RGB, filled=False)
        canvas.circle(target, TARGET_DRAW_RADIUS, TARGET_RGB)
        agent = (self._agent_x, self._agent_y)
        label = "START"
        if self._last_action is not None and self._last_action[0] == MOVE:
            # the agent's heading is its last move's direction: one arrow from its rim shows both
            direction = self._last_action[1]
            frm = self._last_move_from
            canvas.line(frm, agent, ACTION_RGB, width_px=2)  # the move itself
            c, s = math.cos(direction), math.sin(direction)
            rim = (agent[0] + AGENT_DRAW_RADIUS * c, agent[1] + AGENT_DRAW_RADIUS * s)
            canvas.arrow(rim, (1.5 * MOVE_DISTANCE * c, 1.5 * MOVE_DISTANCE * s), BORDER_RGB, width_px=2)
            label = f"MOVE(DIRECTION={direction:+.2f})"
        elif self._last_action is not None:
            label = "CATCH: CAUGHT" if self._caught else "CATCH: MISSED"
        canvas.circle(agent, AGENT_DRAW_RADIUS, AGENT_RGB)
        canvas.text((16, 8), label, TEXT_RGB, scale=2)
        status = f"STEP {self._steps}  ATTEMPTS {self._attempts_left}/{MAX_CATCH_ATTEMPTS}  D={self._distance:.2f}"
        canvas.text((16, 28), status, TEXT_RGB, scale=2)
        return canvas.to_array()


def heuristic(env: gym.Env, obs: np.ndarray) -> tuple[int, np.ndarray]:
    """Scripted policy from the observation alone: CATCH when in reach, else MOVE straight at the target.

    Every MOVE towards a target farther than 0.08 leaves it within ``|distance − 0.1|``, so the agent ends
    within reach after at most ``ceil(2√2 / 0.1) = 29`` moves and never misses a catch.

    Args:
        env: The env (unused; kept for the ``lunar_lander.heuristic(env, s)`` signature).
        obs: An observation of :class:`CatchingPointEnv`.

    Returns:
        An action in the env's format.
    """
    dx, dy, distance = float(obs[0]), float(obs[1]), float(obs[2])
    if distance <= CATCH_RADIUS - 1e-4:  # margin for the float32 observation
        return CATCH, np.zeros(0, np.float32)
    return MOVE, np.array([math.atan2(dy, dx)], np.float32)
