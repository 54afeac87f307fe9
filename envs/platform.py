"""Platform (Masson et al., AAAI 2016) with the dynamics, constants and interface of cycraig/gym-platform."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._canvas import ACTION_RGB, AGENT_RGB, BORDER_RGB, TARGET_RGB, TEXT_RGB, CanvasRenderMixin

# gym-platform's Constants (cycraig/gym-platform, gym_platform/envs/platform_env.py)
PLATFORM_HEIGHT = 40.0  # every platform is this tall and stands on y = 0; the player stands at y = 40
WIDTH1, WIDTH2, WIDTH3 = 250.0, 275.0, 50.0
GAP1, GAP2 = 225.0, 235.0
PLATFORM_X = (0.0, WIDTH1 + GAP1, WIDTH1 + GAP1 + WIDTH2 + GAP2)  # left edges: 0, 475, 985
PLATFORM_W = (WIDTH1, WIDTH2, WIDTH3)
TOTAL_WIDTH = WIDTH1 + WIDTH2 + WIDTH3 + GAP1 + GAP2  # 1035: the right edge of the third platform, the goal
MAX_PLATFORM_WIDTH = max(PLATFORM_W)
MAX_GAP = max(GAP1, GAP2)
MAX_HEIGHT = 1.0  # max(1, the platforms' height differences), which are all 0
ENEMY_SPEED = 30.0
ENEMY_NOISE = 0.5  # per-frame std of the enemies' speed change is ENEMY_NOISE * DT
PLAYER_NOISE = ENEMY_NOISE  # per-frame |N(0, PLAYER_NOISE * DT)| is taken off the player's x speed
SIZE_X, SIZE_Y = 20.0, 30.0  # player and enemies
DT = 0.05  # one frame
MAX_DX, MAX_DY = 100.0, 200.0  # speed bounds
MAX_DX_ON = 70.0  # x speed bound on the ground
MAX_DDX = (MAX_DX - MAX_DX_ON) / DT
MAX_DDY = MAX_DY / DT
JUMP_DEV = 1.0  # std of the (negative) noise on a jump's initial velocity (gym-platform's HOP_DEV = LEAP_DEV)
HOP_DY, LEAP_DY = 35.0, 25.0  # initial upward speed of a hop and of a leap
VELOCITY_DECAY = 0.99  # x speed factor per frame
GRAVITY = 9.8
RUN_FRAMES_TIME = 1.0  # a RUN lasts while this, less DT per frame, stays above 0 (20 frames)
PARAM_MAX = (30.0, 720.0, 430.0)  # RUN power, HOP and LEAP x distance; each parameter's minimum is 0
MAX_FRAMES = 200  # the observation's frame counter is a Discrete(200) (gym-platform's estimate; it holds)
# gym-platform's state scaling: (features + SHIFT) / SCALE
SHIFT = (SIZE_X, 0.0, 0.0, ENEMY_SPEED, 0.0, 0.0, 0.0, 0.0, 0.0)
SCALE = (TOTAL_WIDTH + SIZE_X, MAX_DX, TOTAL_WIDTH, 2 * ENEMY_SPEED) + (
    MAX_PLATFORM_WIDTH,
    MAX_PLATFORM_WIDTH,
    MAX_GAP,
    TOTAL_WIDTH,
    MAX_HEIGHT,
)
# (left edge, next platform's width, gap to it) of the platform section the player's x is in
SECTIONS = (
    (PLATFORM_X[0], WIDTH1, WIDTH2, GAP1),
    (PLATFORM_X[1], WIDTH2, WIDTH3, GAP2),
    (PLATFORM_X[2], WIDTH3, 0.0, 0.0),
)
NOISE_BLOCK = 512  # standard normals drawn from np_random at a time, consumed one per use in order
PLAYER_NOISE_DT, ENEMY_NOISE_DT = PLAYER_NOISE * DT, ENEMY_NOISE * DT  # the frame loop's factors, in its order
ENEMY_RANGE = tuple((PLATFORM_X[i], PLATFORM_X[i] + PLATFORM_W[i] - SIZE_X) for i in range(2))  # enemies' x bounds

RUN, HOP, LEAP = 0, 1, 2  # option indices, in the order of action_trees/platform.yaml
OPTION_NAMES = ("RUN", "HOP", "LEAP")
FIELD_X = (0.0, TOTAL_WIDTH)
FIELD_Y = (0.0, 160.0)
RENDER_PX_PER_UNIT = 0.5


class PlatformEnv(CanvasRenderMixin, gym.Env):
    """Run, hop and leap along three platforms to their right end, past two enemies that patrol the first two.

    ## Description

    The Platform domain of Masson et al. (AAAI 2016), as cycraig/gym-platform implements it (the version that
    MP-DQN, HyAR and later papers report on; commit e932987). One step is one parameterized action, which the
    env simulates in frames of 0.05 s until it is over: a RUN lasts 20 frames, a HOP or LEAP lasts until the
    player stands on a platform again. The player dies by touching an enemy or by falling into a gap.

    ## Action Space

    The ``OneOf`` of ``action_trees/platform.yaml``; an action is ``(option, parameters)``:

    | Index | Option | Parameter         | Effect                                                                   |
    |-------|--------|-------------------|--------------------------------------------------------------------------|
    | 0     | RUN    | power in [0, 30]  | for 20 frames: x speed += power (on the ground, capped at 70)            |
    | 1     | HOP    | dx in [0, 720]    | jump with upward speed 35, x speed set to reach dx on landing            |
    | 2     | LEAP   | dx in [0, 430]    | jump with upward speed 25, x speed set to reach dx on landing            |

    A jump's x speed change is ``clip(dx / (2·dy0/9.8 + 1) − x speed, −600, 200 − dy0)``, then at most ±30 per
    frame; both initial speeds get a negative noise ``−|N(0, 1)|``. Parameters are clipped into their bounds
    and used in float64 (gym-platform computes with the array it is given, so a float32 parameter gives it
    float32 roundings under numpy 2; its fixtures are recorded with float64 parameters). The index may be a
    python or a numpy int.

    ## Observation Space

    gym-platform's ``Tuple((Box(0, 1, (9,)), Discrete(200)))``: the scaled state and the number of frames the
    last action took (0 after a reset). The state (float32, each in [0, 1]):

    | Index | Feature (before scaling)                       | Scaling                 |
    |-------|------------------------------------------------|-------------------------|
    | 0     | player x                                       | (x + 20) / 1055         |
    | 1     | player x speed                                 | / 100                   |
    | 2     | x of the enemy on the player's platform        | / 1035                  |
    | 3     | that enemy's x speed                           | (dx + 30) / 60          |
    | 4, 5  | width of this section's platform, of the next one  | / 275                |
    | 6     | the gap to the next platform                   | / 235                   |
    | 7     | the section's left edge                        | / 1035                  |
    | 8     | height difference to the next platform (0)     | / 1                     |

    The enemy is the second platform's once the player's x exceeds 475; the section is the second platform's
    from x = 475 and the third's from x = 985 (gym-platform's thresholds, in the air too).

    ## Rewards

    Per step, the x distance covered by the step over 1035, so an episode's return is the fraction of the
    course covered: 1 for a run that reaches the end (x ≥ 1035), whatever path it takes.

    ## Starting State

    Deterministic, as in gym-platform: the player stands at x = 0 at rest, each enemy at its platform's right
    end (x = 230 and 730) moving left at 30. Randomness enters through the per-frame noise on the enemies'
    speed and the player's x speed and on every jump (``np_random``, standard normals drawn in blocks and used
    in gym-platform's order, so a seed gives gym-platform's trajectory when its generator is seeded alike).

    ## Episode End

    Terminated when the player reaches x ≥ 1035 (``info["success"] = True``), touches an enemy, or falls below
    the platforms' top. Truncated by the registration's ``TimeLimit`` at 200 steps (gym-platform's).

    ## Arguments

    ``gymnasium.make("hierac_envs/Platform-v0", render_mode=None)``; ``render_mode`` is ``"rgb_array"`` (a
    550x160 frame of the course, enemies, player and last action, at the end of the step) or ``"human"``.
    ``info`` holds ``success`` (bool) and ``frames`` (int, as in the observation).

    Over 200 seeded episodes (``python benchmarks/success_rates.py``) uniformly random actions win 0.0%,
    mean return 0.139. There is no obvious scripted policy (MP-DQN starts its parameter network at
    hand-set values instead); none is bundled.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 15}

    def __init__(self, render_mode: str | None = None) -> None:
        self._setup_rendering(render_mode, "hierac_envs/Platform-v0", FIELD_X, FIELD_Y, RENDER_PX_PER_UNIT)
        self.action_space = spaces.OneOf(
            tuple(
                spaces.Box(low=np.array([0.0], np.float32), high=np.array([high], np.float32), dtype=np.float32)
                for high in PARAM_MAX
            )
        )
        self.observation_space = spaces.Tuple(
            (spaces.Box(low=0.0, high=1.0, shape=(9,), dtype=np.float32), spaces.Discrete(MAX_FRAMES))
        )
        self._state = np.zeros(9, np.float32)
        self._noise: list[float] = []
        self._x = self._y = self._vx = self._vy = 0.0
        self._enemy_x = [0.0, 0.0]
        self._enemy_dx = [0.0, 0.0]
        self._frames = 0
        self._last_action: tuple[int, float] | None = None

    @property
    def agent_xy(self) -> tuple[float, float]:
        """The centre of the player's box in world coordinates."""
        return self._x + SIZE_X / 2, self._y + SIZE_Y / 2

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[tuple[np.ndarray, int], dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._noise = []  # normals drawn from the previous generator
        self._x, self._y, self._vx, self._vy = 0.0, PLATFORM_HEIGHT, 0.0, 0.0
        for i in range(2):
            self._enemy_x[i] = PLATFORM_X[i] + PLATFORM_W[i] - SIZE_X
            self._enemy_dx[i] = -ENEMY_SPEED
        self._frames = 0
        self._last_action = None
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(False)

    def step(self, action: tuple[int, np.ndarray]) -> tuple[tuple[np.ndarray, int], float, bool, bool, dict[str, Any]]:
        index = int(action[0])
        if not 0 <= index <= 2:
            raise ValueError(f"Platform-v0: option index must be 0, 1 or 2 (RUN, HOP, LEAP), got {action[0]!r}")
        param = min(max(float(action[1][0]), 0.0), PARAM_MAX[index])
        self._last_action = (index, param)
        x_start = self._x
        terminal = self._simulate(index, param)
        success = self._x >= TOTAL_WIDTH
        if self.render_mode == "human":
            self.render()
        return self._observation(), (self._x - x_start) / TOTAL_WIDTH, terminal, False, self._info(success)

    def _refill_noise(self) -> None:
        """Puts a block of ``np_random``'s standard normals behind those left; the frame loop pops from the end."""
        self._noise[:0] = self.np_random.standard_normal(NOISE_BLOCK).tolist()[::-1]

    def _simulate(self, index: int, param: float) -> bool:
        """gym-platform's ``_update``, frame by frame, until the action is over; returns whether the episode ends.

        A RUN lasts 20 frames, a jump until the player stands on a platform again. The env spends nearly all its
        time here (a random step takes about 70 frames), so each frame is written out over local variables, with
        gym-platform's float operations in its order: the player's acceleration (Player.accelerate, jump_to on
        the ground), its move, the update of the enemy of the platform the player is over (Enemy.update), then
        the collisions. A frame draws at most four normals, so the block is topped up once per frame.
        """
        noise = self._noise
        normal = noise.pop
        x, y, vx, vy = self._x, self._y, self._vx, self._vy
        enemy_x, enemy_dx = self._enemy_x, self._enemy_dx
        run = index == RUN
        run_ax = min(max(param / DT, -MAX_DDX), MAX_DDX)
        dy0 = HOP_DY if index == HOP else LEAP_DY
        time_left = RUN_FRAMES_TIME
        frames = 0
        terminal = False
        on_ground = _on_platform(x, y)
        while not terminal:
            frames += 1
            if len(noise) < 4:
                self._refill_noise()
            if not on_ground:
                ax, ay = 0.0, -GRAVITY
            elif run:
                ax, ay = run_ax, 0.0
            else:  # jump_to: the speeds that reach ``param`` on landing, less the (negative) jump noise
                dx0 = min(max(param / (2.0 * dy0 / GRAVITY + 1.0) - vx, -MAX_DDX), MAX_DY - dy0)
                noise_x = -abs(JUMP_DEV * normal())
                noise_y = -abs(JUMP_DEV * normal())
                ax = min(max((dx0 + noise_x) / DT, -MAX_DDX), MAX_DDX)
                ay = min(max((dy0 + noise_y) / DT, -MAX_DDY), MAX_DDY)
            vx = vx + ax * DT - abs(PLAYER_NOISE_DT * normal())
            vx = 0.0 if vx < 0.0 else (MAX_DX if vx > MAX_DX else vx)  # Player's clip, then >= 0
            vy += ay * DT
            vy = -MAX_DY if vy < -MAX_DY else (MAX_DY if vy > MAX_DY else vy)
            if on_ground:
                vx = min(max(vx, 0.0), MAX_DX_ON)
            enemy = 1 if x > PLATFORM_X[1] else 0  # the enemy that moves is chosen before the player moves
            x += vx * DT
            x = 0.0 if x < 0.0 else (TOTAL_WIDTH if x > TOTAL_WIDTH else x)
            y += vy * DT
            vx *= VELOCITY_DECAY
            left, right = ENEMY_RANGE[enemy]
            ex, edx = enemy_x[enemy], enemy_dx[enemy]
            if not left < ex < right:  # turn at the platform's ends
                edx = -edx
            edx += ENEMY_NOISE_DT * normal()
            edx = -ENEMY_SPEED if edx < -ENEMY_SPEED else (ENEMY_SPEED if edx > ENEMY_SPEED else edx)
            ex += edx * DT
            enemy_dx[enemy], enemy_x[enemy] = edx, (left if ex < left else (right if ex > right else ex))
            if -SIZE_Y < y < PLATFORM_HEIGHT:  # the player's box may overlap a platform
                for left, width in zip(PLATFORM_X, PLATFORM_W, strict=True):
                    if _overlap(x, y, left, 0.0, width, PLATFORM_HEIGHT):
                        x, y, vy = _decollide(x, y, vy, left, width)
                        vx = 0.0
            terminal = y < PLATFORM_HEIGHT or x >= TOTAL_WIDTH  # fallen, or at the goal
            if not terminal and y < PLATFORM_HEIGHT + SIZE_Y:  # low enough to touch an enemy, whose y overlaps
                ex0, ex1 = enemy_x
                terminal = ex0 - SIZE_X < x < ex0 + SIZE_X or ex1 - SIZE_X < x < ex1 + SIZE_X
            # _on_platform written out: most frames run on the ground, where the call costs about a tenth
            on_ground = y == PLATFORM_HEIGHT and (
                -SIZE_X <= x - PLATFORM_X[0] <= WIDTH1
                or -SIZE_X <= x - PLATFORM_X[1] <= WIDTH2
                or -SIZE_X <= x - PLATFORM_X[2] <= WIDTH3
            )
            if run:
                time_left -= DT
                if not time_left > 0:
                    break
            elif on_ground:
                break
        self._x, self._y, self._vx, self._vy = x, y, vx, vy
        self._frames = frames
        return terminal

    def _observation(self) -> tuple[np.ndarray, int]:
        enemy = 1 if self._x > PLATFORM_X[1] else 0
        section = 0 if self._x < SECTIONS[1][0] else (1 if self._x < SECTIONS[2][0] else 2)
        left, width, next_width, gap = SECTIONS[section]
        features = (self._x, self._vx, self._enemy_x[enemy], self._enemy_dx[enemy], width, next_width, gap, left, 0.0)
        self._state[:] = [(f + s) / k for f, s, k in zip(features, SHIFT, SCALE, strict=True)]
        return self._state.copy(), self._frames

    def _info(self, success: bool) -> dict[str, Any]:
        return {"success": success, "frames": self._frames}

    def _draw(self) -> np.ndarray:
        canvas = self._field((FIELD_X[0], FIELD_Y[0]), (FIELD_X[1], FIELD_Y[1]))
        for left, width in zip(PLATFORM_X, PLATFORM_W, strict=True):
            canvas.rect((left, 0.0), (left + width, PLATFORM_HEIGHT), BORDER_RGB, filled=True)
        for ex in self._enemy_x:
            canvas.rect((ex, PLATFORM_HEIGHT), (ex + SIZE_X, PLATFORM_HEIGHT + SIZE_Y), TARGET_RGB, filled=True)
        cx, cy = self.agent_xy
        if self._vx > 0.0 or self._vy != 0.0:
            canvas.arrow((cx, cy), (0.5 * self._vx, 0.5 * self._vy), ACTION_RGB, width_px=2)  # velocity
        canvas.rect((self._x, self._y), (self._x + SIZE_X, self._y + SIZE_Y), AGENT_RGB, filled=True)
        if self._last_action is None:
            label = "START"
        else:
            index, value = self._last_action
            label = f"{OPTION_NAMES[index]}({'POWER' if index == RUN else 'DX'}={value:.1f})"
        canvas.text((16, 8), label, TEXT_RGB, scale=2)
        canvas.text((16, 28), f"X {self._x:.0f}  FRAMES {self._frames}", TEXT_RGB, scale=2)
        return canvas.to_array()


def _on_platform(x: float, y: float) -> bool:
    """Whether a player at (x, y) stands on a platform: exactly at its top, its box overlapping it in x."""
    if y != PLATFORM_HEIGHT:
        return False
    for left, width in zip(PLATFORM_X, PLATFORM_W, strict=True):
        if -SIZE_X <= x - left <= width:
            return True
    return False


def _decollide(x: float, y: float, vy: float, left: float, width: float) -> tuple[float, float, float]:
    """gym-platform's Player.decollide against a platform: out along the shallower axis; returns (x, y, vy).

    Moving the player out in x also stops it in x, which the caller does after every decollision anyway.
    """
    new_x = left - SIZE_X if x < left else (left + width if x > left + width - SIZE_X else x)
    new_y = -SIZE_Y if y < 0.0 else (PLATFORM_HEIGHT if y > PLATFORM_HEIGHT - SIZE_Y else y)
    if new_x == x:
        return x, new_y, 0.0
    if new_y == y or abs(x - new_x) < abs(y - new_y):
        return new_x, y, vy
    return x, new_y, 0.0


def _overlap(x: float, y: float, ox: float, oy: float, ow: float, oh: float) -> bool:
    """gym-platform's ``_colliding``: a player-sized box at (x, y) strictly overlaps the box (ox, oy, ow, oh)."""
    return ox - SIZE_X < x < ox + ow and oy - SIZE_Y < y < oy + oh
