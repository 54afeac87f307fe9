"""Robot Soccer Goal (Masson et al., AAAI 2016) as cycraig/gym-goal implements it, and HyAR's Hard Goal."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._canvas import ACTION_RGB, AGENT_RGB, BORDER_RGB, HIT_RGB, TARGET_RGB, TEXT_RGB, CanvasRenderMixin
from ._goal_physics import (
    BALL,
    CATCHABLE,
    GOAL_AREA_HALF_WIDTH,
    GOAL_AREA_LENGTH,
    GOAL_DEPTH,
    GOAL_HALF_WIDTH,
    GOAL_LINE,
    KICKABLE,
    MAX_TIME,
    PITCH_LENGTH,
    PITCH_WIDTH,
    PLAYER,
    UNIFORM_BLOCK,
    GoalSim,
    bound,
)

MAX_FRAMES = 200  # gym-goal's Discrete(200) frame counter; the observation caps it at 199 (see the docstring)
KICK_TO_LOW, KICK_TO_HIGH = (0.0, -PITCH_WIDTH / 2), (PITCH_LENGTH, PITCH_WIDTH / 2)  # gym-goal's bounds
SHOT_X = GOAL_LINE + BALL.size  # shots aim at this x, just behind the goal line
# Observation bounds: gym-goal's (x in [0, 20], y in [-15, 15], speeds 1 and 3, angles pi) widened where its
# values leave them: the ball crosses the goal line into the net, bodies get pushed past the lines, and the
# player's orientation is never wrapped (its turns add up).
POS_LOW, POS_HIGH = (-10.0, -25.0), (30.0, 25.0)
PLAYER_O_MAX = 4 * np.pi
# HyAR's Hard Goal shot bands (Raw_RL/main_hard_goal_*.py, c_rate), in units of the goal's half width; the
# third reads [0.2, 0.2] there (the centre band [-0.2, 0.2] was meant, we think) and is kept as it is
SHOT_BANDS = ((-1.0, -0.6), (-0.6, -0.2), (0.2, 0.2), (0.2, 0.6), (0.6, 1.0))
# heuristic's plan: KICK-TO these x (the ball to (0, 0), then to (2.5, 2.5)), then shoot this far from the goal
# centre on the keeper's far side
PLAN_KICKS = (0.0, 2.5)
PLAN_SHOT_Y = 5.25
RENDER_PX_PER_UNIT = 14
FIELD_X = (0.0, GOAL_LINE + GOAL_DEPTH)
FIELD_Y = (-PITCH_WIDTH / 2, PITCH_WIDTH / 2)


class _GoalBase(CanvasRenderMixin, gym.Env):
    """gym-goal's episode loop around :class:`GoalSim`; subclasses map an action to a kick target."""

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}
    _ENV_ID = ""
    _OPTION_NAMES: tuple[str, ...] = ()

    def __init__(self, render_mode: str | None, action_space: spaces.OneOf, features: bool) -> None:
        self._setup_rendering(render_mode, self._ENV_ID, FIELD_X, FIELD_Y, RENDER_PX_PER_UNIT)
        self.action_space = action_space
        self.features = features
        low = [*POS_LOW, -1.0, -1.0, -PLAYER_O_MAX, *POS_LOW, -1.0, -1.0, -np.pi, *POS_LOW, -3.0, -3.0]
        high = [*POS_HIGH, 1.0, 1.0, PLAYER_O_MAX, *POS_HIGH, 1.0, 1.0, np.pi, *POS_HIGH, 3.0, 3.0]
        if features:  # the wrapper's bounds: a unit vector, then the projection's clip
            low += [-1.0, -1.0, -GOAL_HALF_WIDTH]
            high += [1.0, 1.0, 2 * GOAL_HALF_WIDTH]
        self.observation_space = spaces.Tuple(
            (
                spaces.Box(low=np.array(low, np.float32), high=np.array(high, np.float32), dtype=np.float32),
                spaces.Discrete(MAX_FRAMES),
            )
        )
        self.sim = GoalSim(self._draw_uniforms)
        self._time = 0
        self._frames = 0
        self._last_action: tuple[int, tuple[float, float]] | None = None

    @property
    def agent_xy(self) -> tuple[float, float]:
        """The player's position in world coordinates."""
        return self.sim.player.x, self.sim.player.y

    def _draw_uniforms(self) -> list[float]:
        """The next block of uniform doubles of ``np_random``, in draw order."""
        return self.np_random.random(UNIFORM_BLOCK).tolist()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[tuple[np.ndarray, int], dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.sim.discard_uniforms()  # doubles drawn from the previous generator
        self.sim.reset()
        self._time = 0
        self._frames = 0
        self._last_action = None
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(False)

    def _target(self, index: int, params: np.ndarray) -> tuple[float, float, bool]:
        """The kick target of an action and whether it is a shot (which lasts until the episode ends)."""
        raise NotImplementedError

    def shot_at(self, y: float) -> tuple[int, np.ndarray]:
        """An action that shoots at (20.4, y)."""
        raise NotImplementedError

    def step(self, action: tuple[int, np.ndarray]) -> tuple[tuple[np.ndarray, int], float, bool, bool, dict[str, Any]]:
        index = int(action[0])
        if not 0 <= index < len(self._OPTION_NAMES):
            raise ValueError(
                f"{self._ENV_ID[12:]}: option index must be in 0..{len(self._OPTION_NAMES) - 1} "
                f"({', '.join(self._OPTION_NAMES)}), got {action[0]!r}"
            )
        tx, ty, shot = self._target(index, action[1])
        self._last_action = (index, (tx, ty))
        self._time += 1
        self._frames = 0
        if self._time == MAX_TIME:  # gym-goal ends the episode here without acting
            reward, terminated = -self.sim.goal_distance(), True
        else:
            reward, terminated, self._frames = self.sim.play(tx, ty, shot)
        success = reward == 50.0
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, False, self._info(success)

    def _observation(self) -> tuple[np.ndarray, int]:
        state = self.sim.state()
        if self.features:
            state += added_features(state)
        return np.array(state, np.float32), min(self._frames, MAX_FRAMES - 1)

    def _info(self, success: bool) -> dict[str, Any]:
        return {"success": success, "frames": self._frames}

    def _draw(self) -> np.ndarray:
        canvas = self._field((0.0, FIELD_Y[0]), (GOAL_LINE, FIELD_Y[1]))
        canvas.rect((GOAL_LINE, -GOAL_HALF_WIDTH), (GOAL_LINE + GOAL_DEPTH, GOAL_HALF_WIDTH), HIT_RGB, width_px=2)
        area = (GOAL_LINE - GOAL_AREA_LENGTH, -GOAL_AREA_HALF_WIDTH)
        canvas.rect(area, (GOAL_LINE, GOAL_AREA_HALF_WIDTH), BORDER_RGB)
        sim = self.sim
        canvas.circle((sim.keeper.x, sim.keeper.y), CATCHABLE, TARGET_RGB, filled=False)
        canvas.circle((sim.keeper.x, sim.keeper.y), PLAYER.size, TARGET_RGB)
        canvas.circle((sim.ball.x, sim.ball.y), BALL.size, BORDER_RGB)
        label = "START"
        if self._last_action is not None:
            index, (tx, ty) = self._last_action
            canvas.line((sim.ball.x, sim.ball.y), (tx, ty), ACTION_RGB)  # the last target
            label = f"{self._OPTION_NAMES[index].upper()} TO ({tx:.1f}, {ty:.1f})"
        canvas.circle(self.agent_xy, KICKABLE, AGENT_RGB, filled=False)
        canvas.circle(self.agent_xy, PLAYER.size, AGENT_RGB)
        canvas.text((16, 8), label, TEXT_RGB, scale=2)
        canvas.text((16, 28), f"STEP {self._time}  FRAMES {self._frames}", TEXT_RGB, scale=2)
        return canvas.to_array()


def added_features(state: Sequence[float]) -> tuple[float, float, float]:
    """The three features that MP-DQN and HyAR add to a 14-feature state for their agents (their
    ``GoalObservationWrapper``): the unit vector from the keeper to the ball, and the y at which the line
    through keeper and ball meets the goal line (x = 20), clipped into [-7.01, 14.02] as theirs is (its upper
    clip is the goal's full width). With keeper and ball at one x the projection is a post, as theirs (-7.01
    when the ball is above the keeper); a ball on the keeper (their direction is NaN there) gives (0, 0)."""
    kx, ky, bx, by = state[5], state[6], state[10], state[11]
    dx, dy = bx - kx, by - ky
    norm = math.hypot(dx, dy)
    direction = (dx / norm, dy / norm) if norm > 0.0 else (0.0, 0.0)
    if dx == 0.0:
        projection = -GOAL_HALF_WIDTH if ky < by else GOAL_HALF_WIDTH
    else:
        grad = dy / dx
        projection = min(max(grad * GOAL_LINE + by - grad * bx, -GOAL_HALF_WIDTH), 2 * GOAL_HALF_WIDTH)
    return (*direction, projection)


def _box(low: tuple[float, ...], high: tuple[float, ...]) -> spaces.Box:
    return spaces.Box(low=np.array(low, np.float32), high=np.array(high, np.float32), dtype=np.float32)


def _kick_to_target(params: np.ndarray) -> tuple[float, float, bool]:
    """gym-goal's KICK-TO(x, y): its ``kick_to(ball, parameters[0])`` aims at (x, x); y is unused."""
    x = bound(float(params[0]), KICK_TO_LOW[0], KICK_TO_HIGH[0])
    return x, x, False


class GoalEnv(_GoalBase):
    """Score past a keeper that intercepts shots: kick the ball forward, then shoot at a point of the goal.

    ## Description

    The Robot Soccer Goal domain of Masson et al. (AAAI 2016), as cycraig/gym-goal implements it (commit
    8e142be; the version that MP-DQN, HyAR and later papers report on): a player, a ball at its feet and a
    keeper that moves to intercept, on a 20 x 30 half pitch with a 14.02-wide goal. One step is one
    parameterized action, simulated frame by frame until it is over. Physics, noise and constants are the
    RoboCup soccer server's (``hierac_envs._goal_physics``).

    ## Action Space

    The ``OneOf`` of ``action_trees/goal.yaml``; an action is ``(option, parameters)``:

    | Index | Option           | Parameters                 | Effect                                        |
    |-------|------------------|----------------------------|-----------------------------------------------|
    | 0     | KICK-TO          | x in [0, 40], y in [-15, 15] | kick to stop at (x, x) (below), until it rests |
    | 1     | SHOOT-GOAL-LEFT  | y in [-7.01, 7.01]         | kick at (20.4, y) until the episode ends       |
    | 2     | SHOOT-GOAL-RIGHT | y in [-7.01, 7.01]         | the same as SHOOT-GOAL-LEFT (as in gym-goal)   |

    Whenever the ball is not kickable (farther than 1.6), the player turns to it or dashes towards it first.
    gym-goal calls ``kick_to(ball, parameters[0])`` with the first parameter only, so a KICK-TO aims at
    (x, x) and ignores y; this env does the same, since the published results come from that behaviour.
    Parameters are clipped into their bounds and used in float64.

    ## Observation Space

    gym-goal's ``Tuple((Box(14,), Discrete(200)))``: the unscaled state (float32) and the number of frames the
    last action took (0 after a reset and on the 100th step):

    | Index | Feature                                  | Bounds here (gym-goal's)        |
    |-------|------------------------------------------|---------------------------------|
    | 0, 1  | player x, y                              | [-10, 30], [-25, 25] ([0, 20], [-15, 15]) |
    | 2, 3  | player velocity                          | [-1, 1]                         |
    | 4     | player orientation (not wrapped)         | [-4π, 4π] ([-π, π])             |
    | 5–9   | keeper x, y, velocity, orientation       | as the player's, orientation [-π, π] |
    | 10, 11| ball x, y                                | as the player's                 |
    | 12, 13| ball velocity                            | [-3, 3]                         |

    gym-goal's bounds do not hold (the ball enters the net at x > 20, the player's orientation adds up its
    turns), so the Box is wider. Its frame counter can pass 199 (a shot the keeper does not stop takes its
    frames until the episode ends): the observation reports at most 199, ``info["frames"]`` the true count.
    MP-DQN and HyAR feed their agents the state with three added features (their GoalObservationWrapper);
    ``features=True`` (``hierac_envs/GoalFeatures-v0``) appends them to the Box as indices 14-16
    (:func:`added_features`).
    ## Rewards

    50 for a goal; on any other end, minus the ball's distance to the goal mouth; 0 otherwise.

    ## Starting State

    Player at x = 0, y uniform in [-15, 15], facing the goal centre, the ball just inside its kickable
    distance towards the goal, the keeper on the ball-to-goal line inside the goal area, all at rest.
    Random numbers (the start, the soccer server's noise on every push) are uniform doubles of ``np_random``
    drawn in blocks and used in gym-goal's order, so a seed gives gym-goal's trajectory when its generator
    is seeded alike.

    ## Episode End

    Terminated on a goal (``info["success"] = True``), when the keeper catches the ball (within 2), when the
    ball leaves the field, and on the 100th step (gym-goal's ``max_time``: it acts no more, reward as for a
    loss); the registration's ``TimeLimit`` also sets ``truncated`` on that step. As in gym-goal, the net is
    checked only where the ball is after each frame: a ball faster than the net's depth (2.44 per frame, the
    ball's cap is 2.7) can pass it between two frames and count as out, not as a goal.

    ## Arguments

    ``gymnasium.make("hierac_envs/Goal-v0", render_mode=None, features=False)``; ``render_mode`` is
    ``"rgb_array"`` (the pitch, keeper with its catch radius, ball, player with its kickable radius, the last
    target) or ``"human"``; ``features`` adds the published agents' three features to the observation (above;
    ``hierac_envs/GoalFeatures-v0`` sets it). ``info`` holds ``success`` (bool) and ``frames`` (int).

    Over 200 seeded episodes (``python benchmarks/success_rates.py``) uniformly random actions score 0.0%
    (mean return −8.13; HardGoal-v0: 0.0%, −7.61); :func:`heuristic`, a three-step plan, wins 51.5% on both.

    ## Version History

    * v0: initial version.
    """

    _ENV_ID = "hierac_envs/Goal-v0"
    _OPTION_NAMES = ("kick_to", "shoot_goal_left", "shoot_goal_right")

    def __init__(self, render_mode: str | None = None, features: bool = False) -> None:
        shot = _box((-GOAL_HALF_WIDTH,), (GOAL_HALF_WIDTH,))
        super().__init__(render_mode, spaces.OneOf((_box(KICK_TO_LOW, KICK_TO_HIGH), shot, shot)), features)

    def _target(self, index: int, params: np.ndarray) -> tuple[float, float, bool]:
        if index == 0:
            return _kick_to_target(params)
        return SHOT_X, bound(float(params[0]), -GOAL_HALF_WIDTH, GOAL_HALF_WIDTH), True

    def shot_at(self, y: float) -> tuple[int, np.ndarray]:
        return 1, np.array([y], np.float32)


class HardGoalEnv(_GoalBase):
    """Goal with each shot split into ten, each aiming within one band of the goal mouth (HyAR's Hard Goal).

    ## Description

    HyAR's Hard Goal (Li et al., ICLR 2022; TJU-DRL-LAB/self-supervised-rl commit ece9562,
    ``RL_with_Action_Representation/HyAR/Raw_RL/main_hard_goal_*.py``): gym-goal's Goal-v0 (see
    :class:`GoalEnv`: the same simulation, observation, rewards and ends) with 11 parameterized actions
    instead of 3: KICK-TO, and SHOOT-GOAL-LEFT and SHOOT-GOAL-RIGHT five times each, every copy confined to
    one band of the goal mouth.

    ## Action Space

    The ``OneOf`` of ``action_trees/hard_goal.yaml``; an action is ``(option, parameters)``. Option 0 is
    Goal-v0's KICK-TO (x in [0, 40], y in [-15, 15], aims at (x, x)). Options 1–5 (``shoot_left_1..5``) and
    6–10 (``shoot_right_1..5``) shoot at (20.4, y) with one parameter p in [-1, 1], mapped into band k of
    ``(-1, -0.6), (-0.6, -0.2), (0.2, 0.2), (0.2, 0.6), (0.6, 1)`` as HyAR's ``pad_action`` does:
    ``s = p·(lo − hi)/2 + (lo + hi)/2`` (p = 1 gives the band's low end), then ``y = 7.01·s`` (HyAR's
    action scaling, there with float32 bounds: y differs by < 1e-6). Left and right shots are the same, as
    in gym-goal. HyAR's third band is the single point 0.2, so options 3 and 8 always aim at y = 1.402 and
    no option aims within (−1.402, 1.402): kept as HyAR wrote it, since its published figures come from it.

    ## Observation Space

    Goal-v0's, with the same ``features`` switch (``hierac_envs/HardGoalFeatures-v0``). HyAR's agents see the
    state with the three added features (GoalObservationWrapper), scaled.

    ## Rewards, Starting State, Episode End

    Goal-v0's; HyAR also stops its episodes at 150 steps, which the 100-step end makes moot.

    ## Arguments

    ``gymnasium.make("hierac_envs/HardGoal-v0", render_mode=None, features=False)``, as Goal-v0.

    ## Version History

    * v0: initial version.
    """

    _ENV_ID = "hierac_envs/HardGoal-v0"
    _OPTION_NAMES = ("kick_to", *(f"shoot_{side}_{k}" for side in ("left", "right") for k in range(1, 6)))

    def __init__(self, render_mode: str | None = None, features: bool = False) -> None:
        shots = tuple(_box((-1.0,), (1.0,)) for _ in range(10))
        super().__init__(render_mode, spaces.OneOf((_box(KICK_TO_LOW, KICK_TO_HIGH), *shots)), features)

    def _target(self, index: int, params: np.ndarray) -> tuple[float, float, bool]:
        if index == 0:
            return _kick_to_target(params)
        lo, hi = SHOT_BANDS[(index - 1) % 5]
        p = bound(float(params[0]), -1.0, 1.0)
        half = (lo - hi) / 2
        s = p * half + (lo - half)
        return SHOT_X, bound(GOAL_HALF_WIDTH * s, -GOAL_HALF_WIDTH, GOAL_HALF_WIDTH), True

    def shot_at(self, y: float) -> tuple[int, np.ndarray]:
        """The left shot whose band holds y (none holds |y| < 1.402, HyAR's bands' gap: ValueError)."""
        s = y / GOAL_HALF_WIDTH
        for k, (lo, hi) in enumerate(SHOT_BANDS):
            if lo < hi and lo <= s <= hi:
                half = (lo - hi) / 2
                return 1 + k, np.array([(s - (lo - half)) / half], np.float32)
        raise ValueError(f"HardGoal-v0: no shot aims at y = {y} (its bands cover 1.402 <= |y| <= 7.01)")


def heuristic(env: gym.Env, obs: tuple[np.ndarray, int]) -> tuple[int, np.ndarray]:
    """Scripted plan for :class:`GoalEnv` and :class:`HardGoalEnv`: KICK-TO (0, 0), KICK-TO (2.5, 2.5), then shoot
    5.25 from the goal centre on the side away from the keeper (towards +y when the keeper is below the ball).

    The kicks bring the ball near the pitch's centre line, off the keeper's line, before the shot; a
    reference point for learners, not an optimum. Its wins: ``python benchmarks/success_rates.py``.

    Args:
        env: The env (its unwrapped :class:`GoalEnv` or :class:`HardGoalEnv` gives the step count).
        obs: An observation of that env.

    Returns:
        An action in the env's format.
    """
    goal_env = cast(_GoalBase, env.unwrapped)
    if goal_env._time < len(PLAN_KICKS):
        return 0, np.array([PLAN_KICKS[goal_env._time], 0.0], np.float32)
    state = obs[0]
    return goal_env.shot_at(PLAN_SHOT_Y if state[6] < state[11] else -PLAN_SHOT_Y)
