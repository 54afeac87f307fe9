"""Chase and Attack (Fan et al., IJCAI 2019): chase a rule-based runner and attack it three times."""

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

FIELD_HALF = 1.0  # the field is [-FIELD_HALF, FIELD_HALF]^2, walled: positions are clipped to it
RUSH_DISTANCE = 0.06  # RUSH moves the agent this far in the given direction
RUNNER_DISTANCE = 0.04  # the runner moves this far per step, away from the agent
RUNNER_MAX_DEVIATION = math.radians(30.0)  # its flight is turned by a uniform angle in +-this
ATTACK_RANGE = 0.25  # ATTACK hits when the runner is within this distance ...
ATTACK_HALF_ANGLE = math.radians(20.0)  # ... and the direction is within this of the bearing to it
RUNNER_LIVES = 3  # one lost per hit; the episode is won when none is left
RESPAWN_MIN_DISTANCE = 0.8  # after a hit (and at the start) the runner is at least this far from the agent
DISTANCE_REWARD_SCALE = 1.0  # shaping: this times the decrease of the agent-runner distance
HIT_REWARD = 1.0  # per hit that leaves the runner a life
FINAL_HIT_REWARD = 3.0  # on the hit that takes its last life

RUSH, ATTACK = 0, 1  # option indices, in the order of action_trees/chase_attack.yaml
RENDER_PX_PER_UNIT = 200
FIELD_X = FIELD_Y = (-FIELD_HALF, FIELD_HALF)  # the drawn area
AGENT_DRAW_RADIUS = 0.04
RUNNER_DRAW_RADIUS = 0.035


def _wrap(angle: float) -> float:
    """Wraps an angle to [-π, π)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class ChaseAttackEnv(CanvasRenderMixin, gym.Env):
    """Chase a fleeing runner in a walled field and hit it three times.

    ## Description

    The Chase and Attack task of Fan et al. (IJCAI 2019). The agent chases a rule-based runner in the
    walled square [-1, 1]². Each step the agent either rushes (moves 0.06) or attacks in a direction of its
    choice; an attack hits when the runner is within 0.25 and the direction is within 20° of the bearing to
    it. Then, unless it was hit, the runner moves 0.04 directly away from the agent, turned by a uniform
    random angle in ±30°, sliding along the walls (its position is clipped to the field, so only the
    component along a wall remains). The runner is slower than the agent, but it runs as long as the agent
    aims badly. After a hit the runner loses a life and reappears at a uniform random point at least 0.8
    from the agent.

    ## Action Space

    The nested ``OneOf`` of ``action_trees/chase_attack.yaml``; an action is ``(option, parameters)``:

    | Index | Option | Parameters                 | Effect                                              |
    |-------|--------|----------------------------|-----------------------------------------------------|
    | 0     | RUSH   | direction in [-π, π] (rad) | agent += 0.06·(cos, sin)(direction), clipped        |
    | 1     | ATTACK | direction in [-π, π] (rad) | hit if distance ≤ 0.25 and angle error ≤ 20°        |

    Out-of-range parameters are clipped into their bounds; the index may be a python or a numpy int.

    ## Observation Space

    ``Box(8,)`` float32:

    | Index | Observation                 | Min | Max |
    |-------|-----------------------------|-----|-----|
    | 0, 1  | agent x, y                  | -1  | 1   |
    | 2, 3  | runner x, y                 | -1  | 1   |
    | 4, 5  | runner − agent (x, y)       | -2  | 2   |
    | 6     | distance to the runner      | 0   | 3   |
    | 7     | runner lives left / 3       | 0   | 1   |

    ## Rewards

    Chosen here within the spec: ``1.0 · (previous distance − distance)`` each step (dense shaping; left out
    on a hit step, where the respawn jump would punish the hit); +1.0 for a hit that leaves the runner a
    life; +3.0 for the hit that takes its last life. Constants ``DISTANCE_REWARD_SCALE``, ``HIT_REWARD``,
    ``FINAL_HIT_REWARD``.

    ## Starting State

    Agent uniform in [-1, 1]²; runner uniform in [-1, 1]², redrawn until at least 0.8 from the agent (the
    same rule as a respawn); 3 lives.

    ## Episode End

    Terminated when the third hit takes the runner's last life (win, ``info["success"] = True``); there is
    no loss state. Truncated at 200 steps by the registration's ``TimeLimit``.

    ## Arguments

    ``gymnasium.make("hierac_envs/ChaseAttack-v0", render_mode=None)``; ``render_mode`` is ``"rgb_array"``
    (a 432x480 frame: field, agent with heading and attack cone, runner with its lives, the last action with
    its parameter) or ``"human"`` (needs pygame).

    ``info`` holds ``success`` (bool), ``hit`` (bool: this step's attack hit), ``lives`` (int) and
    ``distance`` (float).

    Measured over 200 seeded episodes (``reset(seed=0..199)``, ``action_space.seed(0)``) through
    ``gymnasium.make`` by ``python benchmarks/success_rates.py`` (``--episodes 2000`` for 2000):
    :func:`heuristic` wins 100.0% (95 steps on average, 123 at most); a uniformly random policy
    (``action_space.sample()``) wins 0.0% (also 0.0% over 2000 episodes).

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 15}

    def __init__(self, render_mode: str | None = None) -> None:
        self._setup_rendering(render_mode, "hierac_envs/ChaseAttack-v0", FIELD_X, FIELD_Y, RENDER_PX_PER_UNIT)
        direction = spaces.Box(
            low=np.array([-math.pi], np.float32), high=np.array([math.pi], np.float32), dtype=np.float32
        )
        self.action_space = spaces.OneOf((direction, direction))
        f = FIELD_HALF
        low = np.array([-f, -f, -f, -f, -2.0 * f, -2.0 * f, 0.0, 0.0], np.float32)
        high = np.array([f, f, f, f, 2.0 * f, 2.0 * f, 3.0 * f, 1.0], np.float32)
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self._obs = np.zeros(8, np.float32)
        self._agent_x = self._agent_y = self._runner_x = self._runner_y = self._distance = 0.0
        self._lives = RUNNER_LIVES
        self._steps = 0
        self._last_action: tuple[int, float] | None = None
        self._last_hit = False

    @property
    def agent_xy(self) -> tuple[float, float]:
        """The agent's position in world coordinates."""
        return self._agent_x, self._agent_y

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        x, y = self.np_random.uniform(-FIELD_HALF, FIELD_HALF, size=2)
        self._agent_x, self._agent_y = float(x), float(y)
        self._respawn_runner()
        self._lives = RUNNER_LIVES
        self._steps = 0
        self._last_action = None
        self._last_hit = False
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(False)

    def _respawn_runner(self) -> None:
        while True:  # the farthest corner is always >= sqrt(2) away, so this ends quickly
            x, y = self.np_random.uniform(-FIELD_HALF, FIELD_HALF, size=2)
            if math.hypot(x - self._agent_x, y - self._agent_y) >= RESPAWN_MIN_DISTANCE:
                break
        self._runner_x, self._runner_y = float(x), float(y)
        self._distance = math.hypot(self._runner_x - self._agent_x, self._runner_y - self._agent_y)

    def step(self, action: tuple[int, np.ndarray]) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        index, params = action
        index = int(index)
        if index != RUSH and index != ATTACK:
            raise ValueError(f"ChaseAttack-v0: option index must be 0 (RUSH) or 1 (ATTACK), got {action[0]!r}")
        direction = min(max(float(params[0]), -math.pi), math.pi)
        self._steps += 1
        self._last_action = (index, direction)
        hit = success = False
        if index == RUSH:
            self._agent_x = min(max(self._agent_x + RUSH_DISTANCE * math.cos(direction), -FIELD_HALF), FIELD_HALF)
            self._agent_y = min(max(self._agent_y + RUSH_DISTANCE * math.sin(direction), -FIELD_HALF), FIELD_HALF)
        else:
            bearing = math.atan2(self._runner_y - self._agent_y, self._runner_x - self._agent_x)
            hit = self._distance <= ATTACK_RANGE and abs(_wrap(direction - bearing)) <= ATTACK_HALF_ANGLE
        if hit:
            self._lives -= 1
            success = self._lives == 0
            reward = FINAL_HIT_REWARD if success else HIT_REWARD
            if not success:
                self._respawn_runner()
        else:
            last_distance = self._distance
            self._move_runner()
            reward = DISTANCE_REWARD_SCALE * (last_distance - self._distance)
        self._last_hit = hit
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, success, False, self._info(success)

    def _move_runner(self) -> None:
        away = math.atan2(self._runner_y - self._agent_y, self._runner_x - self._agent_x)
        heading = away + RUNNER_MAX_DEVIATION * (2.0 * self.np_random.random() - 1.0)
        # clipping to the walls keeps the component along a wall: the runner slides
        self._runner_x = min(max(self._runner_x + RUNNER_DISTANCE * math.cos(heading), -FIELD_HALF), FIELD_HALF)
        self._runner_y = min(max(self._runner_y + RUNNER_DISTANCE * math.sin(heading), -FIELD_HALF), FIELD_HALF)
        self._distance = math.hypot(self._runner_x - self._agent_x, self._runner_y - self._agent_y)

    def _observation(self) -> np.ndarray:
        ax, ay, rx, ry = self._agent_x, self._agent_y, self._runner_x, self._runner_y
        self._obs[:] = (ax, ay, rx, ry, rx - ax, ry - ay, self._distance, self._lives / RUNNER_LIVES)
        return self._obs.copy()

    def _info(self, success: bool) -> dict[str, Any]:
        return {"success": success, "hit": self._last_hit, "lives": self._lives, "distance": self._distance}

    def _draw(self) -> np.ndarray:
        canvas = self._field((-FIELD_HALF, -FIELD_HALF), (FIELD_HALF, FIELD_HALF))
        runner = (self._runner_x, self._runner_y)
        canvas.circle(runner, RUNNER_DRAW_RADIUS, TARGET_RGB)
        agent = (self._agent_x, self._agent_y)
        canvas.circle(agent, ATTACK_RANGE, BORDER_RGB, filled=False)  # attack range
        label = "START"
        if self._last_action is not None:
            option, direction = self._last_action
            c, s = math.cos(direction), math.sin(direction)
            if option == RUSH:
                rim = (agent[0] + AGENT_DRAW_RADIUS * c, agent[1] + AGENT_DRAW_RADIUS * s)
                canvas.arrow(rim, (2.0 * RUSH_DISTANCE * c, 2.0 * RUSH_DISTANCE * s), ACTION_RGB, width_px=2)
                label = f"RUSH(DIRECTION={direction:+.2f})"
            else:
                colour = HIT_RGB if self._last_hit else ACTION_RGB
                for side in (-ATTACK_HALF_ANGLE, 0.0, ATTACK_HALF_ANGLE):  # the attack cone
                    a = direction + side
                    canvas.line(
                        agent, (agent[0] + ATTACK_RANGE * math.cos(a), agent[1] + ATTACK_RANGE * math.sin(a)), colour, 2
                    )
                label = f"ATTACK(DIRECTION={direction:+.2f}) {'HIT' if self._last_hit else 'MISS'}"
            rim = (agent[0] + AGENT_DRAW_RADIUS * c, agent[1] + AGENT_DRAW_RADIUS * s)
            tip = (agent[0] + 1.8 * AGENT_DRAW_RADIUS * c, agent[1] + 1.8 * AGENT_DRAW_RADIUS * s)
            canvas.line(rim, tip, BORDER_RGB, width_px=3)  # heading
        canvas.circle(agent, AGENT_DRAW_RADIUS, AGENT_RGB)
        canvas.text((16, 8), label, TEXT_RGB, scale=2)
        canvas.text(
            (16, 28), f"STEP {self._steps}  LIVES {self._lives}/{RUNNER_LIVES}  D={self._distance:.2f}", TEXT_RGB, 2
        )
        return canvas.to_array()


def heuristic(env: gym.Env, obs: np.ndarray) -> tuple[int, np.ndarray]:
    """Scripted policy from the observation alone: ATTACK at the bearing when in range, else RUSH at it.

    The attack is judged against the runner's current position (the runner moves after the agent), so an
    attack within range aimed at the bearing always hits.

    Args:
        env: The env (unused; kept for the ``lunar_lander.heuristic(env, s)`` signature).
        obs: An observation of :class:`ChaseAttackEnv`.

    Returns:
        An action in the env's format.
    """
    dx, dy, distance = float(obs[4]), float(obs[5]), float(obs[6])
    bearing = np.array([math.atan2(dy, dx)], np.float32)
    if distance <= ATTACK_RANGE - 1e-4:  # margin for the float32 observation
        return ATTACK, bearing
    return RUSH, bearing
