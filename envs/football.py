"""Half Field Football (Fan et al., IJCAI 2019) and its three-level variant, on a shared pymunk world.

``HalfFieldFootballEnv`` is the paper's task: HFO's DASH / TURN / KICK on half a RoboCup pitch with no
goalie. ``Football3LevelEnv`` is the same task with a three-level action tree and an action mask. The
mechanics (pymunk, RoboCup-like constants) are in :mod:`hierac_envs._football_physics`; this module holds
the rules, the reward, the observation, the rendering and the scripted heuristics.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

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
    Canvas,
    CanvasRenderMixin,
)
from ._football_physics import (
    BALL_DECAY,
    BALL_RADIUS,
    BALL_SPEED_MAX,
    DASH_POWER_RATE,
    GOAL_HALF_WIDTH,
    GOAL_LINE_X,
    KICKABLE_MARGIN,
    PITCH_HALF_WIDTH,
    PITCH_LENGTH,
    PLAYER_DECAY,
    PLAYER_RADIUS,
    PLAYER_SPEED_MAX,
    POST_RADIUS,
    POSTS,
    WALL_X_MAX,
    WALL_X_MIN,
    WALL_Y_MAX,
    FootballPhysics,
    aim_kick,
    effective_kick_power,
    wrap_angle,
)

# episode rules
GOAL_SCORE_HALF_WIDTH = GOAL_HALF_WIDTH - BALL_RADIUS  # a goal: the ball centre crosses x = 52.5 with |y| < this
UNTOUCHED_LIMIT = 100  # steps without a kick that end the episode
BALL_START_LOW, BALL_START_HIGH = (10.0, -20.0), (40.0, 20.0)
PLAYER_START_LOW, PLAYER_START_HIGH = (5.0, -25.0), (45.0, 25.0)
RESET_OPTIONS = ("player_xy", "heading_deg", "ball_xy", "ball_velocity")  # override the random start
START_MIN_GAP = 0.1  # m between player and ball surfaces at the start (the player is resampled)

# reward (HFO's, Hausknecht & Stone 2016, with distances in metres scaled by these weights)
APPROACH_REWARD = 0.1  # per metre the player closes on the ball, until the ball is first kickable
KICKABLE_BONUS = 1.0  # once, on the step the ball first becomes kickable
BALL_TO_GOAL_REWARD = 0.3  # per metre the ball closes on the goal centre
GOAL_REWARD = 5.0

# observation scales
HALF_LENGTH = PITCH_LENGTH / 2.0  # x is observed as (x - 26.25) / 26.25
REL_SCALE = PITCH_LENGTH  # relative vectors and distances are observed in units of 52.5 m
PLAYER_VEL_SCALE = PLAYER_SPEED_MAX * PLAYER_DECAY  # the fastest observed (decayed) player velocity
BALL_VEL_SCALE = BALL_SPEED_MAX * BALL_DECAY

# three-level SHOOT: targets on the goal line; the attacker faces +x with y up, so left is +y
SHOOT_TARGETS_Y = (4.5, 0.0, -4.5)  # left, centre, right
SHOOT_POWER = 100.0

DASH, TURN, KICK, SHOOT, NOOP = range(5)  # commands (the flat tree's option indices are the first three)
COMMAND_NAMES = ("DASH", "TURN", "KICK", "SHOOT", "NOOP")
SHOOT_NAMES = ("LEFT", "CENTRE", "RIGHT")

# rendering: the half pitch at 8 px/m; player and ball are drawn larger than life, centred where they are
RENDER_PX_PER_M = 8
PLAYER_DRAW_RADIUS = 0.5
BALL_DRAW_RADIUS = 0.4
POST_DRAW_RADIUS = 0.5


def _box(low: list[float], high: list[float]) -> spaces.Box:
    return spaces.Box(low=np.array(low, np.float32), high=np.array(high, np.float32), dtype=np.float32)


def _param(value: Any, low: float, high: float) -> float:
    """A parameter as a float clipped into [low, high]; NaN is an error."""
    value = float(value)
    if not low <= value <= high:
        if value != value:
            raise ValueError(f"Football: an action parameter is NaN (expected a number in [{low}, {high}])")
        value = low if value < low else high
    return value


def _observation_space() -> spaces.Box:
    # bounds that hold everywhere: bodies stay inside the walls (0.01 covers the few mm of contact
    # overlap); speeds are capped, so velocities are within [-1, 1] (1.5 is float slack); every
    # relative vector fits in the walls' diagonal
    x_lo, x_hi = (WALL_X_MIN - HALF_LENGTH) / HALF_LENGTH, (WALL_X_MAX - HALF_LENGTH) / HALF_LENGTH
    y_hi = WALL_Y_MAX / PITCH_HALF_WIDTH
    rel = math.hypot(WALL_X_MAX - WALL_X_MIN, 2.0 * WALL_Y_MAX) / REL_SCALE
    pos_lo, pos_hi = [x_lo - 0.01, -y_hi - 0.01], [x_hi + 0.01, y_hi + 0.01]
    low = [*pos_lo, -1.5, -1.5, -1.0, -1.0, *pos_lo, -rel, -rel, -1.5, -1.5, -rel, -rel, 0, 0, 0, 0, 0]
    high = [*pos_hi, 1.5, 1.5, 1.0, 1.0, *pos_hi, rel, rel, 1.5, 1.5, rel, rel, rel, rel, 1, 1, 1]
    return _box(low, high)


class _FootballEnv(CanvasRenderMixin, gym.Env):
    """Pitch, rules, reward, observation and rendering shared by both Football envs.

    A subclass sets ``action_space`` and implements ``_command(action)``, which maps an action to one of
    the commands DASH, TURN, KICK, SHOOT, NOOP with its two parameters.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}
    _ENV_ID = "hierac_envs/Football"

    def __init__(self, render_mode: str | None = None) -> None:
        self._setup_rendering(
            render_mode, self._ENV_ID, (0.0, PITCH_LENGTH + 2.0), (-PITCH_HALF_WIDTH, PITCH_HALF_WIDTH), RENDER_PX_PER_M
        )
        self.observation_space = _observation_space()
        self._physics = FootballPhysics()
        self._d_pb = self._d_bg = 0.0  # player-ball and ball-goal-centre distances
        self._untouched = 0  # steps since the last kick
        self._reached = False  # the ball has been kickable in this episode
        self._kickable = False
        self._last: tuple[int, float, float] | None = None  # last command and parameters, for render

    @property
    def agent_xy(self) -> tuple[float, float]:
        """The player's position (m)."""
        return self._physics.px, self._physics.py

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        bx, by = rng.uniform(BALL_START_LOW, BALL_START_HIGH)
        while True:
            px, py = rng.uniform(PLAYER_START_LOW, PLAYER_START_HIGH)
            if math.hypot(px - bx, py - by) >= PLAYER_RADIUS + BALL_RADIUS + START_MIN_GAP:
                break
        heading = rng.uniform(-math.pi, math.pi)
        if options:
            (px, py), heading, (bx, by) = self._placement(options, (px, py), heading, (bx, by))
        self._physics.reset((px, py), heading, (bx, by))
        if options and "ball_velocity" in options:
            self._physics.bvx, self._physics.bvy = (float(v) for v in options["ball_velocity"])
        self._kickable = self._reached = self._physics.kickable()
        self._d_pb = math.hypot(bx - px, by - py)
        self._d_bg = math.hypot(GOAL_LINE_X - bx, by)
        self._untouched = 0
        self._last = None
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(False)

    def _placement(self, options: dict[str, Any], player: Any, heading: float, ball: Any) -> tuple[Any, float, Any]:
        unknown = set(options) - set(RESET_OPTIONS)
        if unknown:
            raise ValueError(
                f"{self._ENV_ID}: unknown reset options {sorted(unknown)}; expected some of {RESET_OPTIONS}"
            )
        player = options.get("player_xy", player)
        ball = options.get("ball_xy", ball)
        if "heading_deg" in options:
            heading = math.radians(float(options["heading_deg"]))
        if math.hypot(ball[0] - player[0], ball[1] - player[1]) < PLAYER_RADIUS + BALL_RADIUS:
            raise ValueError(f"{self._ENV_ID}: reset options place the player on the ball ({player}, {ball})")
        return player, heading, ball

    def step(self, action):
        command, a, b = self._command(action)
        physics = self._physics
        kicked = False
        if command == DASH:
            physics.dash(a, b)
        elif command == TURN:
            physics.turn(a)
        elif command == KICK:
            kicked = physics.kick(a, b)
        elif command == SHOOT:
            kicked = physics.shoot_at(GOAL_LINE_X, SHOOT_TARGETS_Y[int(a)], SHOOT_POWER)
        self._last = (command, a, b)
        physics.advance()
        self._untouched = 0 if kicked else self._untouched + 1
        reward, success, terminated = self._rules()
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, False, self._info(success)

    def _rules(self) -> tuple[float, bool, bool]:
        """Reward, success and termination of the step just simulated (see the class docstring)."""
        p = self._physics
        bx, by = p.bx, p.by
        d_pb = math.hypot(bx - p.px, by - p.py)
        d_bg = math.hypot(GOAL_LINE_X - bx, by)
        success = out = False
        if bx > GOAL_LINE_X:
            # where the ball's last straight path crossed the goal line (nothing behind the line deflects it)
            y_cross = by - (bx - GOAL_LINE_X) * p.bvy / p.bvx if p.bvx > 0.0 else by
            success = abs(y_cross) < GOAL_SCORE_HALF_WIDTH
            out = not success
            if success:
                d_bg = abs(y_cross)
        else:
            out = bx < 0.0 or abs(by) > PITCH_HALF_WIDTH
        self._kickable = p.ball_gap() <= KICKABLE_MARGIN
        reward = BALL_TO_GOAL_REWARD * (self._d_bg - d_bg)
        if not self._reached:
            reward += APPROACH_REWARD * (self._d_pb - d_pb)
            if self._kickable:
                reward += KICKABLE_BONUS
                self._reached = True
        if success:
            reward += GOAL_REWARD
        self._d_pb, self._d_bg = d_pb, d_bg
        return reward, success, success or out or self._untouched >= UNTOUCHED_LIMIT

    def _observation(self) -> np.ndarray:
        p = self._physics
        c, s = math.cos(p.heading), math.sin(p.heading)
        dx, dy = p.bx - p.px, p.by - p.py
        gx, gy = GOAL_LINE_X - p.px, -p.py
        return np.array(
            (
                (p.px - HALF_LENGTH) / HALF_LENGTH,
                p.py / PITCH_HALF_WIDTH,
                p.pvx / PLAYER_VEL_SCALE,
                p.pvy / PLAYER_VEL_SCALE,
                c,
                s,
                (p.bx - HALF_LENGTH) / HALF_LENGTH,
                p.by / PITCH_HALF_WIDTH,
                (c * dx + s * dy) / REL_SCALE,
                (c * dy - s * dx) / REL_SCALE,
                (c * p.bvx + s * p.bvy) / BALL_VEL_SCALE,
                (c * p.bvy - s * p.bvx) / BALL_VEL_SCALE,
                (c * gx + s * gy) / REL_SCALE,
                (c * gy - s * gx) / REL_SCALE,
                self._d_pb / REL_SCALE,
                self._d_bg / REL_SCALE,
                1.0 if self._kickable else 0.0,
                min(self._untouched / UNTOUCHED_LIMIT, 1.0),
                1.0 if self._reached else 0.0,
            ),
            dtype=np.float32,
        )

    def _info(self, success: bool) -> dict[str, Any]:
        return {"success": success}

    def _command(self, action: Any) -> tuple[int, float, float]:
        raise NotImplementedError

    def _action_label(self) -> str:
        if self._last is None:
            return "START"
        command, a, b = self._last
        if command in (DASH, KICK):
            return f"{COMMAND_NAMES[command]}(POWER={a:.0f}, DIR={b:+.0f} DEG)"
        if command == TURN:
            return f"TURN(DIR={a:+.0f} DEG)"
        if command == SHOOT:
            return f"SHOOT({SHOOT_NAMES[int(a)]})"
        return "BALL ACTION MASKED: NOTHING"

    # rendering -----------------------------------------------------------------------------------

    def _draw(self) -> np.ndarray:
        canvas = self._field((0.0, -PITCH_HALF_WIDTH), (GOAL_LINE_X, PITCH_HALF_WIDTH))
        p = self._physics
        canvas.line((GOAL_LINE_X, -GOAL_HALF_WIDTH), (GOAL_LINE_X, GOAL_HALF_WIDTH), HIT_RGB, width_px=5)
        for post in POSTS:
            canvas.circle(post, max(POST_RADIUS, POST_DRAW_RADIUS), BORDER_RGB)
        if self._last is not None:
            self._draw_action_arrow(canvas, *self._last)
        c, s = math.cos(p.heading), math.sin(p.heading)
        rim = (p.px + PLAYER_DRAW_RADIUS * c, p.py + PLAYER_DRAW_RADIUS * s)
        tip = (p.px + 2.2 * PLAYER_DRAW_RADIUS * c, p.py + 2.2 * PLAYER_DRAW_RADIUS * s)
        canvas.line(rim, tip, BORDER_RGB, width_px=3)  # heading
        canvas.circle((p.bx, p.by), max(BALL_RADIUS, BALL_DRAW_RADIUS), TARGET_RGB)
        if self._kickable:  # the kickable area: a ball centre inside this circle can be kicked
            reach = PLAYER_RADIUS + BALL_RADIUS + KICKABLE_MARGIN
            canvas.circle((p.px, p.py), reach, HIT_RGB, filled=False, width_px=2)
        canvas.circle((p.px, p.py), PLAYER_DRAW_RADIUS, AGENT_RGB)  # last, so that it is always on top
        canvas.text((16, 8), self._action_label(), TEXT_RGB, scale=2)
        status = f"UNTOUCHED {self._untouched}  BALL {self._d_pb:.1f}  GOAL {self._d_bg:.1f}"
        canvas.text((16, 28), status, TEXT_RGB, scale=2)
        return canvas.to_array()

    def _draw_action_arrow(self, canvas: Canvas, command: int, a: float, b: float) -> None:
        """DASH and TURN: an arrow from the player; KICK and SHOOT: from the ball."""
        p = self._physics
        if command == SHOOT:
            angle, length = math.atan2(SHOOT_TARGETS_Y[int(a)] - p.by, GOAL_LINE_X - p.bx), 8.0
        elif command == TURN:
            angle, length = p.heading, 4.0
        elif command in (DASH, KICK):
            angle, length = p.heading + math.radians(b), 1.0 + 0.08 * a  # 9 m at power 100
        else:
            return
        start = (p.bx, p.by) if command in (KICK, SHOOT) else (p.px, p.py)
        canvas.arrow(start, (length * math.cos(angle), length * math.sin(angle)), ACTION_RGB, width_px=2)


class HalfFieldFootballEnv(_FootballEnv):
    """Score on an empty goal from anywhere in the half pitch, with HFO's DASH, TURN and KICK.

    ## Description

    The Half Field Football task of Fan et al. (IJCAI 2019): a self-made Half Field Offense (HFO) with one
    attacker and no goalie, simulated with pymunk (one ``Space`` per env, 0.1 s per step) with
    rcssserver-like constants. The half pitch is x in [0, 52.5] m, y in [-34, 34] m (y up), the goal line
    is x = 52.5 with posts (static circles, radius 0.06 m) at (52.5, +-7.01). The player is a circle of
    radius 0.3 m, the ball one of 0.11 m; player-ball, ball-post and player-post contacts are pymunk
    collisions (ball off a post: elasticity 0.5; player-ball: inelastic, so running into the ball pushes
    it and a ball kicked into the player stops on it). Walls 5 m beyond the lines keep the player (and a
    dead ball) near the pitch. Each step of a contact is cut at the exact time of impact, so that nothing
    tunnels, not even a 3 m/step ball through a post.

    Speeds are in metres per step. Per step, as in rcssserver: the command changes a velocity, both bodies
    move for 0.1 s, then the player's velocity decays x0.4 and the ball's x0.94.

    ## Action Space

    The nested ``OneOf`` of ``action_trees/half_field_football.yaml``; an action is ``(option, params)``,
    e.g. ``(2, np.array([80.0, 10.0], np.float32))`` = KICK(80, 10 deg). Angles are degrees relative to
    the body, counter-clockwise positive.

    | Index | Option | Parameters                                  | Effect (directions relative to the body) |
    |-------|--------|---------------------------------------------|------------------------------------------|
    | 0     | DASH   | power in [0, 100], direction in [-180, 180] | player velocity += 0.006·power m/step    |
    |       |        |                                             | along heading + direction (no turning)   |
    | 1     | TURN   | direction in [-180, 180]                    | heading += direction                     |
    | 2     | KICK   | power in [0, 100], direction in [-180, 180] | if kickable: ball velocity += effective  |
    |       |        |                                             | power along heading + direction          |

    The player's speed is capped at 1 m/step, the ball's at 3 m/step; a KICK while the ball is not
    kickable does nothing. A steady DASH(100) moves the player 1 m/step (0.6 + 0.4·v). The ball is
    kickable while the gap between the two surfaces is at most 0.7 m. Effective power (rcssserver) =
    ``0.03·power·(1 − 0.25·|ball angle off the heading|/180° − 0.25·gap/0.7)``: 3 m/step for KICK(100) on a
    touching ball straight ahead, half that for a ball behind the body at the edge of the kickable area.
    Out-of-range parameters are clipped into their bounds; the index may be a python or a numpy int.

    ## Observation Space

    ``Box(19,)`` float32, in the attacker's terms: positions scaled so that the pitch is [-1, 1]²,
    relative vectors and distances in units of 52.5 m, "body" means rotated into the player's frame
    (x along the heading, y to its left), velocities are the (decayed) m/step of the next step.

    | Index  | Observation                                              | Bounds          |
    |--------|----------------------------------------------------------|-----------------|
    | 0, 1   | player x, y: ((x − 26.25)/26.25, y/34)                   | ±1.20, ±1.16    |
    | 2, 3   | player velocity (world) / 0.4                            | ±1.5            |
    | 4, 5   | cos, sin of the heading                                  | ±1              |
    | 6, 7   | ball x, y (scaled as the player's)                       | ±1.20, ±1.16    |
    | 8, 9   | ball − player (body) / 52.5                              | ±1.91           |
    | 10, 11 | ball velocity (body) / 2.82                              | ±1.5            |
    | 12, 13 | goal centre (52.5, 0) − player (body) / 52.5             | ±1.91           |
    | 14     | player-ball distance (centres) / 52.5                    | [0, 1.91]       |
    | 15     | ball-goal-centre distance / 52.5                         | [0, 1.91]       |
    | 16     | 1 if the ball is kickable else 0                         | [0, 1]          |
    | 17     | steps since the last kick / 100                          | [0, 1]          |
    | 18     | 1 once the ball has been kickable in this episode        | [0, 1]          |

    The bounds hold everywhere the bodies can be (inside the walls). On the pitch, positions and
    velocities are within [-1, 1]; relative vectors and distances reach 1.64 (the half pitch's diagonal).

    ## Rewards

    HFO's shaping (Hausknecht & Stone 2016), per step, with d in metres:
    ``0.3·(d_ball-goal(t−1) − d_ball-goal(t))`` (ball to the goal centre; on a goal, d(t) is the distance
    of the crossing point from the goal centre) ``+ 0.1·(d_player-ball(t−1) − d_player-ball(t))`` (only
    until the ball is first kickable in the episode) ``+ 1`` on the step the ball first becomes kickable
    (not if it starts kickable) ``+ 5`` on a goal.

    ## Starting State

    Ball uniform in x in [10, 40], y in [-20, 20]; player uniform in x in [5, 45], y in [-25, 25]
    (redrawn if it would touch the ball), heading uniform in [-180°, 180°); both at rest.

    ## Episode End

    Terminated on a goal: the ball's centre crosses x = 52.5 with |y| < 7.01 − 0.11 = 6.90 (between the
    posts' centres, the whole ball inside; y is taken where the ball's last straight path crossed the line),
    ``info["success"] = True`` on that step. Terminated without success when the ball's centre leaves the
    half pitch (x < 0, |y| > 34, or x > 52.5 outside the mouth) or when no kick (a KICK while kickable,
    any power) has been made for 100 steps; pushing the ball by running into it moves it, and may score,
    but is not a kick. Truncated at 500 steps by the registration's ``TimeLimit``.

    ## Arguments

    ``gymnasium.make("hierac_envs/HalfFieldFootball-v0", render_mode=None)``: ``render_mode`` is
    ``"rgb_array"`` (a 468x624 (width x height) frame: the half pitch, goal and posts, the ball, the
    player drawn at 0.5 m radius on its true centre with its heading and, while the ball is kickable,
    the kickable area; the last action as a label and an arrow) or ``"human"`` (the same in a pygame
    window; needs pygame). ``info`` holds ``success`` (bool).

    ``reset(options=...)`` may place the bodies (for tests and curricula): ``player_xy`` and ``ball_xy``
    (m), ``heading_deg``, ``ball_velocity`` (m/step); whatever is not given is drawn as usual.

    Measured over 200 seeded episodes (``reset(seed=0..199)``, ``action_space.seed(0)``) through
    ``gymnasium.make`` by ``python benchmarks/success_rates.py``: :func:`heuristic` wins 100.0% (mean episode
    45.6 steps); a uniformly random policy (``action_space.sample()``) wins 0.0% (almost every random episode
    ends untouched at step 100).

    ## Version History

    * v0: initial version.
    """

    _ENV_ID = "hierac_envs/HalfFieldFootball-v0"

    def __init__(self, render_mode: str | None = None) -> None:
        super().__init__(render_mode)
        self.action_space = spaces.OneOf(
            (_box([0.0, -180.0], [100.0, 180.0]), _box([-180.0], [180.0]), _box([0.0, -180.0], [100.0, 180.0]))
        )

    def _command(self, action: Any) -> tuple[int, float, float]:
        try:
            index, params = action
            index = int(index)
        except (TypeError, ValueError) as error:
            raise ValueError(f"{self._ENV_ID}: an action is (option, params), got {action!r}") from error
        if index == DASH or index == KICK:
            return index, _param(params[0], 0.0, 100.0), _param(params[1], -180.0, 180.0)
        if index == TURN:
            return TURN, _param(params[0], -180.0, 180.0), 0.0
        raise ValueError(f"{self._ENV_ID}: option index must be 0, 1 or 2 (DASH, TURN, KICK), got {index}")


class Football3LevelEnv(_FootballEnv):
    """Half Field Football with a three-level action tree and an action mask.

    ## Description

    :class:`HalfFieldFootballEnv`'s pitch, physics, reward and episode rules; only the action tree
    differs. It has discrete internal nodes, continuous leaves, a discrete leaf and a per-node mask::

        action (discrete)
        ├── move (discrete)
        │   ├── dash  (continuous: power [0, 100], direction [-180, 180])
        │   └── turn  (continuous: direction [-180, 180])
        └── ball (discrete)                     masked out while the ball is not kickable
            ├── kick  (continuous: power [0, 100], direction [-180, 180])
            └── shoot (discrete leaf: left, centre, right)

    ## Action Space

    The nested ``OneOf`` of ``action_trees/football_3level.yaml``:
    ``OneOf([OneOf([Box(2), Box(1)]), OneOf([Box(2), Discrete(3)])])``. Examples:
    ``(0, (0, np.array([50.0, 0.0], np.float32)))`` = DASH(50, 0°), ``(0, (1, np.array([30.0])))`` =
    TURN(30°), ``(1, (0, np.array([100.0, -5.0])))`` = KICK(100, −5°), ``(1, (1, 2))`` = SHOOT(right).
    DASH, TURN and KICK are those of :class:`HalfFieldFootballEnv`. SHOOT is a KICK at power 100 aimed so
    that the ball then moves straight at a point on the goal line: y = +4.5 (left), 0 (centre), −4.5
    (right). The attacker faces the goal (+x) and y is up, so left is +y. The kick allows for the ball's
    own velocity when a kick of that power can. Its effective power falls off as a KICK's does.

    ``info["action_masks"] = {"action": np.array([True, kickable])}`` on reset and on every step.
    An action on the masked ``ball`` branch (sent while the ball is not kickable) does nothing: the step
    passes as if the player had waited (bodies move on, the untouched count goes up).

    ## Observation Space

    The same ``Box(19,)`` as :class:`HalfFieldFootballEnv`. Index 16 (kickable) equals the mask's
    second entry.

    ## Rewards

    As :class:`HalfFieldFootballEnv`: 0.3 per metre the ball closes on the goal centre, 0.1 per metre the
    player closes on the ball until it is first kickable, +1 when it first is, +5 for a goal.

    ## Starting State

    As :class:`HalfFieldFootballEnv`.

    ## Episode End

    As :class:`HalfFieldFootballEnv` (a SHOOT counts as a kick). Truncated at 500 steps by the
    registration's ``TimeLimit``.

    ## Arguments

    ``gymnasium.make("hierac_envs/Football3Level-v0", render_mode=None)``, as
    :class:`HalfFieldFootballEnv`. ``info`` holds ``success`` (bool) and ``action_masks``.

    Measured over 200 seeded episodes (``reset(seed=0..199)``, ``action_space.seed(0)``) through
    ``gymnasium.make`` by ``python benchmarks/success_rates.py``: :func:`heuristic_3level` wins 100.0% (mean
    episode 45.6 steps); a uniformly random policy (``action_space.sample()``, ignoring the mask) wins 1.5%.

    ## Version History

    * v0: initial version.
    """

    _ENV_ID = "hierac_envs/Football3Level-v0"

    def __init__(self, render_mode: str | None = None) -> None:
        super().__init__(render_mode)
        move = spaces.OneOf((_box([0.0, -180.0], [100.0, 180.0]), _box([-180.0], [180.0])))
        ball = spaces.OneOf((_box([0.0, -180.0], [100.0, 180.0]), spaces.Discrete(3)))
        self.action_space = spaces.OneOf((move, ball))

    def _command(self, action: Any) -> tuple[int, float, float]:
        try:
            branch, (option, value) = action
            branch, option = int(branch), int(option)
        except (TypeError, ValueError) as error:
            raise ValueError(f"{self._ENV_ID}: an action is (branch, (option, value)), got {action!r}") from error
        if branch == 0 and option == 0:
            return DASH, _param(value[0], 0.0, 100.0), _param(value[1], -180.0, 180.0)
        if branch == 0 and option == 1:
            return TURN, _param(value[0], -180.0, 180.0), 0.0
        if branch == 1 and option == 0:
            command = (KICK, _param(value[0], 0.0, 100.0), _param(value[1], -180.0, 180.0))
        elif branch == 1 and option == 1:
            if not 0 <= int(value) < len(SHOOT_TARGETS_Y):
                raise ValueError(f"{self._ENV_ID}: SHOOT takes 0, 1 or 2 (left, centre, right), got {value!r}")
            command = (SHOOT, float(int(value)), 0.0)
        else:
            raise ValueError(
                f"{self._ENV_ID}: action must be (0, (0, dash) | (1, turn)) or (1, (0, kick) | (1, shoot)), "
                f"got indices ({branch}, {option})"
            )
        return command if self._kickable else (NOOP, 0.0, 0.0)  # the masked branch does nothing

    def _info(self, success: bool) -> dict[str, Any]:
        return {"success": success, "action_masks": {"action": np.array([True, self._kickable], dtype=bool)}}


# heuristics -------------------------------------------------------------------------------------------

HEURISTIC_BEHIND_GAP = 0.3  # m between player and ball surfaces when lining up a shot
HEURISTIC_CLEARANCE = 0.8  # m between surfaces when walking round the ball
HEURISTIC_KICK_CONE = math.radians(60.0)  # kick only along directions this close to player -> ball
HEURISTIC_FACE_ANGLE = math.radians(90.0)  # turn to face a slow kickable ball further off the heading
HEURISTIC_PREDICT_STEPS = 20


class _Seen(NamedTuple):
    """What the heuristic reads off an observation, in metres, m/step and radians (world frame)."""

    px: float
    py: float
    pvx: float
    pvy: float
    heading: float
    bx: float
    by: float
    bvx: float
    bvy: float
    kickable: bool


def _seen(obs: np.ndarray) -> _Seen:
    o = [float(v) for v in obs]
    c, s = o[4], o[5]
    vbx, vby = o[10] * BALL_VEL_SCALE, o[11] * BALL_VEL_SCALE  # body frame
    return _Seen(
        o[0] * HALF_LENGTH + HALF_LENGTH,
        o[1] * PITCH_HALF_WIDTH,
        o[2] * PLAYER_VEL_SCALE,
        o[3] * PLAYER_VEL_SCALE,
        math.atan2(s, c),
        o[6] * HALF_LENGTH + HALF_LENGTH,
        o[7] * PITCH_HALF_WIDTH,
        c * vbx - s * vby,
        s * vbx + c * vby,
        o[16] > 0.5,
    )


def _plan(obs: np.ndarray) -> tuple[int, float, float]:
    """Go behind the ball (seen from the goal centre), then kick it at full power at the goal centre."""
    w = _seen(obs)
    if w.kickable:
        shot = _shot(w)
        if shot is not None:
            return shot
    return _run_behind_ball(w)


def _shot(w: _Seen) -> tuple[int, float, float] | None:
    """A full-power kick at the goal centre (or a turn to face the ball first), or None when such a
    kick would send the ball through the player."""
    gx, gy = GOAL_LINE_X - w.bx, -w.by
    g = math.hypot(gx, gy)
    to_ball = math.atan2(w.by - w.py, w.bx - w.px)
    ball_angle = wrap_angle(to_ball - w.heading)
    gap = math.hypot(w.bx - w.px, w.by - w.py) - PLAYER_RADIUS - BALL_RADIUS
    kick = aim_kick(gx / g, gy / g, w.bvx, w.bvy, effective_kick_power(100.0, ball_angle, gap))
    if abs(wrap_angle(kick - to_ball)) >= HEURISTIC_KICK_CONE:
        return None
    if abs(ball_angle) > HEURISTIC_FACE_ANGLE and math.hypot(w.bvx, w.bvy) < 0.05:
        return TURN, math.degrees(ball_angle), 0.0
    return KICK, 100.0, math.degrees(wrap_angle(kick - w.heading))


def _run_behind_ball(w: _Seen) -> tuple[int, float, float]:
    """A DASH toward the point behind the ball (where it will be), walking round it if it is in the way."""
    n = min(math.hypot(w.bx - w.px, w.by - w.py) / PLAYER_SPEED_MAX, HEURISTIC_PREDICT_STEPS)
    travel = (1.0 - BALL_DECAY**n) / (1.0 - BALL_DECAY)  # the ball's rolling distance in n steps / speed
    bx, by = w.bx + w.bvx * travel, w.by + w.bvy * travel
    g = math.hypot(GOAL_LINE_X - bx, by)
    ux, uy = (GOAL_LINE_X - bx) / g, -by / g
    behind = PLAYER_RADIUS + BALL_RADIUS + HEURISTIC_BEHIND_GAP
    tx, ty = bx - ux * behind, by - uy * behind
    clear = PLAYER_RADIUS + BALL_RADIUS + HEURISTIC_CLEARANCE
    if (w.px - bx) * ux + (w.py - by) * uy > -0.4 * clear:
        # not yet behind the ball: go round it on the player's side, to a point beside and behind it
        side = 1.0 if ux * (w.py - by) - uy * (w.px - bx) >= 0.0 else -1.0
        tx, ty = bx - side * uy * clear - ux * 0.5 * clear, by + side * ux * clear - uy * 0.5 * clear
    # dead-beat velocity control: this step's motion is v + accel; aim it at the target
    mx, my = tx - w.px, ty - w.py
    m = math.hypot(mx, my)
    if m > PLAYER_SPEED_MAX:
        mx, my = mx * PLAYER_SPEED_MAX / m, my * PLAYER_SPEED_MAX / m
    ax, ay = mx - w.pvx, my - w.pvy
    power = min(100.0, math.hypot(ax, ay) / DASH_POWER_RATE)
    return DASH, power, math.degrees(wrap_angle(math.atan2(ay, ax) - w.heading))


def heuristic(env: gym.Env, obs: np.ndarray) -> tuple[int, np.ndarray]:
    """Scripted policy for :class:`HalfFieldFootballEnv`, from the observation alone.

    It runs to a point just behind the ball as seen from the goal centre (leading a moving ball, walking
    round it when it is in the way), turns to face a slow ball that is far off its heading, and kicks at
    full power toward the goal centre (correcting the aim for the ball's own velocity).

    Args:
        env: The env (unused; kept for the ``lunar_lander.heuristic(env, s)`` signature).
        obs: An observation of :class:`HalfFieldFootballEnv`.

    Returns:
        An action in the env's format, e.g. ``(2, array([100., -12.], float32))``.
    """
    command, a, b = _plan(obs)
    if command == TURN:
        return TURN, np.array([a], np.float32)
    return command, np.array([a, b], np.float32)


def heuristic_3level(env: gym.Env, obs: np.ndarray) -> tuple[int, tuple[int, Any]]:
    """Scripted policy for :class:`Football3LevelEnv`: :func:`heuristic`'s plan, with its kicks at the goal
    centre sent as SHOOT(centre) (the same full-power kick, aimed by the env).

    Args:
        env: The env (unused).
        obs: An observation of :class:`Football3LevelEnv`.

    Returns:
        An action in the env's format, e.g. ``(1, (1, 1))``.
    """
    command, a, b = _plan(obs)
    if command == KICK:
        return 1, (1, 1)
    if command == TURN:
        return 0, (1, np.array([a], np.float32))
    return 0, (0, np.array([a, b], np.float32))
