"""Moving (Fan et al., IJCAI 2019), with the dynamics and constants of the public gym-hybrid ``Moving-v0``."""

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

# gym-hybrid's MovingEnv defaults (thomashirtz/gym-hybrid, environments.py and agents.py)
FIELD_HALF = 1.0  # the field is [-FIELD_HALF, FIELD_HALF]^2; leaving it loses
TARGET_RADIUS = 0.1  # win: distance to the target centre < this with speed exactly 0
MAX_ACCELERATION = 0.5  # ACCELERATE(power): speed += MAX_ACCELERATION * power
MAX_TURN = math.pi / 2  # TURN(direction): heading += MAX_TURN * direction
BRAKE_VALUE = 0.1  # BRAKE: speed = 0 if speed < BRAKE_VALUE else speed - BRAKE_VALUE
DELTA_T = 0.005  # after every action: position += DELTA_T * speed * (cos, sin)(heading)
STEP_PENALTY = 0.001  # reward per step: previous distance - distance - STEP_PENALTY
WIN_REWARD = 1.0  # added on the winning step
LOSS_REWARD = -1.0  # replaces the step reward on leaving the field or at the step limit
MAX_STEPS = 200  # the registration's time limit; the env counts steps for LOSS_REWARD and the observation

ACCELERATE, TURN, BRAKE = 0, 1, 2  # option indices, in the order of action_trees/moving.yaml
OPTION_NAMES = ("ACCELERATE", "TURN", "BRAKE")
RENDER_PX_PER_UNIT = 200
FIELD_X = FIELD_Y = (-FIELD_HALF, FIELD_HALF)  # the drawn area
AGENT_DRAW_RADIUS = 0.05  # gym-hybrid's player radius (drawing only: the agent is a point)


class MovingEnv(CanvasRenderMixin, gym.Env):
    """Reach a circular target area and stop inside it, steering a point that always moves along its heading.

    ## Description

    The Moving task of Fan et al. (IJCAI 2019), with the dynamics and constants of gym-hybrid's
    ``Moving-v0`` (which implements it). The agent moves along its heading at its speed; it can accelerate,
    turn or brake, and wins by coming to a standstill (speed exactly 0) within 0.1 of the target centre.
    Only a BRAKE from a speed below 0.1 stops the agent, so it must plan its braking distance.

    ## Action Space

    The nested ``OneOf`` of ``action_trees/moving.yaml``; an action is ``(option, parameters)``:

    | Index | Option     | Parameters          | Effect                                               |
    |-------|------------|---------------------|------------------------------------------------------|
    | 0     | ACCELERATE | power in [0, 1]     | speed += 0.5·power                                   |
    | 1     | TURN       | direction in [-1, 1]| heading += (π/2)·direction (mod 2π)                  |
    | 2     | BRAKE      | none (shape ``(0,)``)| speed = 0 if speed < 0.1 else speed − 0.1           |

    After every action: position += 0.005·speed·(cos, sin)(heading). Out-of-range parameters are clipped
    into their bounds; the index may be a python or a numpy int.

    ## Observation Space

    ``Box(10,)`` float32 (gym-hybrid's layout, with bounds that hold):

    | Index | Observation                        | Min   | Max  |
    |-------|------------------------------------|-------|------|
    | 0, 1  | agent x, y                         | -1.5  | 1.5  |
    | 2     | speed                              | 0     | 100  |
    | 3, 4  | cos θ, sin θ (heading)             | -1    | 1    |
    | 5, 6  | target x, y                        | -0.9  | 0.9  |
    | 7     | distance to the target centre      | 0     | 3.4  |
    | 8     | 1 if distance ≤ 0.1 else 0         | 0     | 1    |
    | 9     | steps taken / 200 (at most 1)      | 0     | 1    |

    The position can leave [-1, 1] only on the step that ends the episode, by at most 0.005·100.
    Speed is capped at 100, which cannot bind within 200 steps from rest.

    ## Rewards

    gym-hybrid's: ``previous distance − distance − 0.001`` per step; on the winning step that plus 1;
    −1 (instead) on leaving the field or on the 200th step. gym-hybrid gives the time-limit −1 one step
    later (``step > 200``); here the episode ends at 200, the registration's time limit, so the env counts
    its own steps and gives the −1 on step 200.

    ## Starting State

    Target centre uniform in [-0.9, 0.9]²; agent uniform in [-1, 1]², heading uniform in [0, 2π), speed 0.
    As in gym-hybrid, an agent that happens to start in the target area (about 0.8% of episodes) wins on its
    first action that keeps the speed at 0 (BRAKE, TURN, or ACCELERATE(0)).

    ## Episode End

    Terminated on a win (``info["success"] = True``), when the agent leaves the field (``|x| > 1`` or
    ``|y| > 1``, loss), or on the 200th step (loss). The time limit is part of the task: the observation
    carries the step count and running out of time costs −1, so its end is a termination (gym-hybrid's
    ``done``), and a learner must not bootstrap past it. The registration's ``TimeLimit`` also sets
    ``truncated`` on that step.

    ## Arguments

    ``gymnasium.make("hierac_envs/Moving-v0", render_mode=None, max_steps=200)``: ``max_steps`` is the
    step of the time-limit loss (−1, terminated) and the scale of the observation's time feature (keep it
    equal to the TimeLimit);
    ``render_mode`` is ``"rgb_array"`` (a 432x480 frame: field, target area, agent with heading and velocity,
    last action with its parameter) or ``"human"`` (needs pygame).

    ``info`` holds ``success`` (bool), ``distance`` (float) and ``speed`` (float).

    Measured over 200 seeded episodes (``reset(seed=0..199)``, ``action_space.seed(0)``) through
    ``gymnasium.make`` by ``python benchmarks/success_rates.py`` (``--episodes 2000`` for 2000):
    :func:`heuristic` wins 100.0% (74 steps on average, 129 at most); a uniformly random policy
    (``action_space.sample()``) wins 1.5% (0.75% over 2000 episodes, every one of them an episode that starts in
    the target area).

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 30}
    _ENV_ID = "hierac_envs/Moving-v0"

    def __init__(self, render_mode: str | None = None, max_steps: int = MAX_STEPS) -> None:
        if max_steps <= 0:
            raise ValueError(f"{self._ENV_ID}: max_steps must be positive, got {max_steps}")
        self._setup_rendering(render_mode, self._ENV_ID, FIELD_X, FIELD_Y, RENDER_PX_PER_UNIT)
        self.max_steps = int(max_steps)
        # never binds within max_steps steps from rest; keeps the observation bounds finite
        self._max_speed = MAX_ACCELERATION * self.max_steps
        self.action_space = spaces.OneOf(
            (
                spaces.Box(low=np.array([0.0], np.float32), high=np.array([1.0], np.float32), dtype=np.float32),
                spaces.Box(low=np.array([-1.0], np.float32), high=np.array([1.0], np.float32), dtype=np.float32),
                spaces.Box(low=0.0, high=0.0, shape=(0,), dtype=np.float32),
            )
        )
        pos = FIELD_HALF + DELTA_T * self._max_speed  # farthest out the terminal step can reach
        t = FIELD_HALF - TARGET_RADIUS
        dist = math.hypot(pos + t, pos + t)
        low = np.array([-pos, -pos, 0.0, -1.0, -1.0, -t, -t, 0.0, 0.0, 0.0], np.float32)
        high = np.array([pos, pos, self._max_speed, 1.0, 1.0, t, t, dist, 1.0, 1.0], np.float32)
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self._obs = np.zeros(10, np.float32)
        self._x = self._y = self._theta = self._speed = 0.0
        self._target_x = self._target_y = self._distance = 0.0
        self._steps = 0
        self._last_action: tuple[int, float] | None = None

    @property
    def agent_xy(self) -> tuple[float, float]:
        """The agent's position in world coordinates."""
        return self._x, self._y

    @property
    def motion_angle(self) -> float:
        """The direction the agent moves in: its heading."""
        return self._theta

    def _accelerate(self, amount: float) -> None:
        """ACCELERATE: the speed grows by ``amount`` along the heading, which is also the motion's."""
        self._speed = min(self._speed + amount, self._max_speed)

    def _brake(self) -> None:
        """BRAKE: the speed falls by 0.1, to a standstill below 0.1."""
        self._speed = 0.0 if self._speed < BRAKE_VALUE else self._speed - BRAKE_VALUE

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        limit = FIELD_HALF - TARGET_RADIUS
        tx, ty = self.np_random.uniform(-limit, limit, size=2)
        x, y = self.np_random.uniform(-FIELD_HALF, FIELD_HALF, size=2)
        self._target_x, self._target_y = float(tx), float(ty)
        self._x, self._y = float(x), float(y)
        self._theta = float(self.np_random.uniform(0.0, 2.0 * math.pi))
        self._speed = 0.0
        self._distance = math.hypot(self._x - self._target_x, self._y - self._target_y)
        self._steps = 0
        self._last_action = None
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(False)

    def step(self, action: tuple[int, np.ndarray]) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        index, params = action
        index = int(index)
        self._steps += 1
        if index == ACCELERATE:
            power = min(max(float(params[0]), 0.0), 1.0)
            self._accelerate(MAX_ACCELERATION * power)
            self._last_action = (ACCELERATE, power)
        elif index == TURN:
            direction = min(max(float(params[0]), -1.0), 1.0)
            self._theta = (self._theta + MAX_TURN * direction) % (2.0 * math.pi)
            self._last_action = (TURN, direction)
        elif index == BRAKE:
            self._brake()
            self._last_action = (BRAKE, 0.0)
        else:
            raise ValueError(
                f"{self._ENV_ID}: option index must be 0, 1 or 2 (ACCELERATE, TURN, BRAKE), got {action[0]!r}"
            )
        motion = self.motion_angle
        self._x += DELTA_T * self._speed * math.cos(motion)
        self._y += DELTA_T * self._speed * math.sin(motion)
        last_distance = self._distance
        self._distance = math.hypot(self._x - self._target_x, self._y - self._target_y)

        success = self._distance < TARGET_RADIUS and self._speed == 0.0
        out = abs(self._x) > FIELD_HALF or abs(self._y) > FIELD_HALF
        timed_out = self._steps >= self.max_steps
        if success:
            reward = last_distance - self._distance - STEP_PENALTY + WIN_REWARD
        elif out or timed_out:
            reward = LOSS_REWARD
        else:
            reward = last_distance - self._distance - STEP_PENALTY
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, success or out or timed_out, False, self._info(success)

    def _observation(self) -> np.ndarray:
        self._obs[:] = (
            self._x,
            self._y,
            self._speed,
            math.cos(self._theta),
            math.sin(self._theta),
            self._target_x,
            self._target_y,
            self._distance,
            1.0 if self._distance <= TARGET_RADIUS else 0.0,
            min(self._steps / self.max_steps, 1.0),
        )
        return self._obs.copy()

    def _info(self, success: bool) -> dict[str, Any]:
        return {"success": success, "distance": self._distance, "speed": self._speed}

    def _draw(self) -> np.ndarray:
        canvas = self._field((-FIELD_HALF, -FIELD_HALF), (FIELD_HALF, FIELD_HALF))
        inside = self._distance < TARGET_RADIUS
        canvas.circle((self._target_x, self._target_y), TARGET_RADIUS, HIT_RGB if inside else TARGET_RGB, False, 2)
        c, s = math.cos(self._theta), math.sin(self._theta)
        agent = (self._x, self._y)
        # velocity arrow: 20 steps ahead at the current speed, from the rim outward
        mc, ms = math.cos(self.motion_angle), math.sin(self.motion_angle)
        rim = (self._x + AGENT_DRAW_RADIUS * mc, self._y + AGENT_DRAW_RADIUS * ms)
        reach = 20 * DELTA_T * self._speed
        if reach > 0.0:
            canvas.arrow(rim, (reach * mc, reach * ms), ACTION_RGB, width_px=2)
        base = (self._x + AGENT_DRAW_RADIUS * c, self._y + AGENT_DRAW_RADIUS * s)
        tip = (self._x + 1.6 * AGENT_DRAW_RADIUS * c, self._y + 1.6 * AGENT_DRAW_RADIUS * s)
        canvas.line(base, tip, BORDER_RGB, width_px=3)  # heading
        canvas.circle(agent, AGENT_DRAW_RADIUS, AGENT_RGB)
        if self._last_action is None:
            label = "START"
        else:
            option, value = self._last_action
            label = {ACCELERATE: f"ACCELERATE(POWER={value:.2f})", TURN: f"TURN(DIRECTION={value:+.2f})"}.get(
                option, "BRAKE"
            )
        canvas.text((16, 8), label, TEXT_RGB, scale=2)
        status = f"STEP {self._steps}  SPEED {self._speed:.2f}  D={self._distance:.2f}"
        canvas.text((16, 28), status, TEXT_RGB, scale=2)
        return canvas.to_array()


class SlidingEnv(MovingEnv):
    """Moving on ice: the agent keeps sliding in the direction it was pushed, whatever its heading.

    ## Description

    gym-hybrid's ``Sliding-v0``: :class:`MovingEnv`'s task, constants, observation, rewards, start and end,
    with another agent. TURN turns the heading only; the agent moves along its velocity, which ACCELERATE
    changes by adding a push of 0.5·power along the heading to it (a vector sum, so a push across the motion
    turns it and one against it slows it), and which BRAKE shortens by 0.1 (to a standstill below 0.1, after
    which the motion follows the heading again). The observation is gym-hybrid's, the same as Moving's: it
    shows the heading and the speed but not the velocity's direction, so a policy that turns while sliding has
    to remember where it is going.

    ## Action Space

    As :class:`MovingEnv`'s, the ``OneOf`` of ``action_trees/sliding.yaml`` (``moving.yaml``'s tree):
    ACCELERATE(power in [0, 1]), TURN(direction in [-1, 1]), BRAKE. (gym-hybrid's own ``Tuple(Discrete(3),
    Box(2))``, both parameters in one box, is what hierac's ``"concat"`` codec reads with that tree.)

    ## Observation Space, Rewards, Starting State, Episode End

    As :class:`MovingEnv`'s, with the same ending on the 200th step (gym-hybrid's one step later). gym-hybrid
    keeps the velocity's direction from the previous episode at a reset; it acts only once the agent moves,
    and the first push from a standstill sets it to the heading, so here it starts as the heading.

    ## Arguments

    ``gymnasium.make("hierac_envs/Sliding-v0", render_mode=None, max_steps=200)``, as :class:`MovingEnv`; the
    frame's velocity arrow shows the direction of motion, the short line the heading.

    Measured over 200 seeded episodes by ``python benchmarks/success_rates.py``: :func:`heuristic` (which
    brakes to a standstill before it turns) wins 100.0% (74 steps on average, 129 at most); a uniformly random
    policy wins 1.5% (the episodes that start in the target area, as on Moving).

    ## Version History

    * v0: initial version.
    """

    _ENV_ID = "hierac_envs/Sliding-v0"

    def __init__(self, render_mode: str | None = None, max_steps: int = MAX_STEPS) -> None:
        self._phi = 0.0  # the velocity's direction
        super().__init__(render_mode, max_steps)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = super().reset(seed=seed, options=options)
        self._phi = self._theta
        return obs, info

    @property
    def motion_angle(self) -> float:
        """The direction the agent slides in: its velocity's, not its heading's."""
        return self._phi

    def _accelerate(self, amount: float) -> None:
        """ACCELERATE: the push of ``amount`` along the heading is added to the velocity (gym-hybrid's polar
        vector sum)."""
        across = self._phi - self._theta
        speed = math.sqrt(amount**2 + self._speed**2 + 2 * amount * self._speed * math.cos(across))
        self._phi = self._theta + math.atan2(self._speed * math.sin(across), amount + self._speed * math.cos(across))
        self._speed = min(speed, self._max_speed)

    def _brake(self) -> None:
        """BRAKE as on Moving; at a standstill the motion follows the heading again."""
        super()._brake()
        if self._speed == 0.0:
            self._phi = self._theta


def stopping_distance(speed: float) -> float:
    """Distance covered while braking from ``speed`` to a standstill with repeated BRAKEs."""
    distance = 0.0
    while speed >= BRAKE_VALUE:
        speed -= BRAKE_VALUE
        distance += DELTA_T * speed
    return distance


HEURISTIC_CRUISE_SPEED = 4.0  # fast enough to cross the field in time, slow enough to brake precisely
HEURISTIC_HEADING_TOLERANCE = 0.02  # rad: turn when the bearing error exceeds this


def heuristic(env: gym.Env, obs: np.ndarray) -> tuple[int, np.ndarray]:
    """Scripted policy from the observation alone: face the target, speed up, brake to stop on its centre.

    It turns whenever the bearing error exceeds 0.02 rad, accelerates towards a cruise speed of 4, and
    brakes as soon as the braking distance (:func:`stopping_distance`) reaches the distance left. On
    :class:`SlidingEnv` it brakes to a standstill before it turns.

    Args:
        env: The env (only its kind is read: Moving or Sliding).
        obs: An observation of :class:`MovingEnv` or :class:`SlidingEnv`.

    Returns:
        An action in the env's format.
    """
    x, y, speed, cos_t, sin_t, tx, ty, distance = (float(v) for v in obs[:8])
    if distance < TARGET_RADIUS and speed < BRAKE_VALUE:
        return BRAKE, np.zeros(0, np.float32)
    error = math.atan2(ty - y, tx - x) - math.atan2(sin_t, cos_t)
    error = (error + math.pi) % (2.0 * math.pi) - math.pi
    if speed > 0.0 and stopping_distance(speed) >= distance - 0.5 * TARGET_RADIUS:
        return BRAKE, np.zeros(0, np.float32)
    if abs(error) > HEURISTIC_HEADING_TOLERANCE:
        if speed > 0.0 and isinstance(env.unwrapped, SlidingEnv):  # a turn would not redirect the slide
            return BRAKE, np.zeros(0, np.float32)
        return TURN, np.array([max(min(error / MAX_TURN, 1.0), -1.0)], np.float32)
    power = max(min((HEURISTIC_CRUISE_SPEED - speed) / MAX_ACCELERATION, 1.0), 0.0)
    return ACCELERATE, np.array([power], np.float32)
