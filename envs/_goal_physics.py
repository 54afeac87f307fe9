"""The Robot Soccer Goal simulation of cycraig/gym-goal (player, keeper, ball), frame by frame.

Shared by ``Goal-v0`` and ``HardGoal-v0``, which differ only in how an action maps onto gym-goal's two
behaviours, KICK-TO and SHOOT-GOAL. Constants and equations are gym-goal's (``gym_goal/envs/config.py``,
``goal_env.py``, ``util.py`` at commit 8e142be), from the RoboCup soccer server manual 7.07. Random numbers
come from the env's ``np_random``, uniform doubles drawn in blocks and used in gym-goal's order, so that a
seed gives gym-goal's trajectory when its generator is seeded alike.

The frames of an action run in one loop over local floats (:meth:`GoalSim.play`): an action takes tens of
frames of a few scalar operations each, and attribute look-ups and calls would cost more than those. Every
expression keeps gym-goal's operations in gym-goal's order, so that the doubles are the same. Only the clips
of the player's and the keeper's pushes (their ``accel_max`` and ``speed_max``, 1) are left out, since they
never act: a push is at most 0.12 (the keeper's intercept) plus noise of at most a tenth of the speed, and
the decay of 0.4 per frame (collisions only reverse velocities) keeps every velocity component below 0.09
before a push and 0.23 after it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

PITCH_LENGTH = 40.0  # the simulated half pitch is x in [0, PITCH_LENGTH / 2], y in [-PITCH_WIDTH / 2, ...]
PITCH_WIDTH = 30.0
GOAL_LINE = PITCH_LENGTH / 2  # x = 20
GOAL_HALF_WIDTH = 14.02 / 2  # the goal mouth is y in [-7.01, 7.01]
GOAL_DEPTH = 2.44
GOAL_AREA_LENGTH = 5.5
GOAL_AREA_HALF_WIDTH = 18.32 / 2
KICKABLE = 0.9 + 0.7  # player size plus the kickable margin
CATCHABLE = 2.0  # the keeper catches a ball closer than this (with probability 1)
CATCH_PROBABILITY = 1.0
INERTIA_MOMENT = 5.0
MIN_POWER, MAX_POWER = -100.0, 100.0
KICK_TO_SLOW = 0.1  # a KICK-TO lasts until the ball is slower than this and kickable
MAX_TIME = 100  # gym-goal's max_time: the 100th step ends the episode without acting
GOAL_REWARD = 50.0
START_EPSILON = 1e-12  # the ball starts this much inside the kickable distance (gym-goal's MACHINE_EPSILON)
UNIFORM_BLOCK = 512  # uniform doubles drawn from np_random at a time
FRAME_DRAWS = 7  # the most doubles a frame uses: the player's or the ball's push (3), the keeper's (3), the catch


@dataclass(frozen=True)
class BodyConfig:
    """gym-goal's PLAYER_CONFIG / BALL_CONFIG."""

    power_rate: float
    size: float
    rand: float
    accel_max: float
    speed_max: float
    decay: float


PLAYER = BodyConfig(power_rate=0.006, size=0.9, rand=0.1, accel_max=1.0, speed_max=1.0, decay=0.4)
BALL = BodyConfig(power_rate=0.027, size=0.4, rand=0.05, accel_max=2.7, speed_max=2.7, decay=0.94)
# Derived constants, each computed as gym-goal computes it on every frame (so it is the same double)
PLAYER_RAND, PLAYER_SPREAD = PLAYER.rand, PLAYER.rand - -PLAYER.rand  # a player's noise: uniform(-rand, rand)
PLAYER_DECAY, BALL_DECAY = PLAYER.decay, BALL.decay
BALL_LOSS = 1 - BALL.decay  # the share of its velocity the ball loses per frame (it rolls v / BALL_LOSS)
DASH_RATE = 10.0 * PLAYER.power_rate  # the player's dash(10)
INTERCEPT_RATE = 20.0 * PLAYER.power_rate  # the keeper's push towards a ball heading for the goal
FOLLOW_RATE = 8.0 * PLAYER.power_rate  # the keeper's push towards where the ball will stop
PLAYERS_TOUCH = PLAYER.size + PLAYER.size  # two bodies closer than the sum of their sizes collide
PLAYER_BALL_TOUCH = PLAYER.size + BALL.size
KEEPER_REACH = GOAL_HALF_WIDTH + CATCHABLE  # the keeper intercepts a ball heading within this of the centre
NET_BACK = GOAL_LINE + GOAL_DEPTH
HALF_PITCH_WIDTH = PITCH_WIDTH / 2
ANGLE_CLOSE = math.pi / 8  # the player dashes when facing the ball within this, else turns to it


class Body:
    """Position, velocity and orientation of one entity."""

    __slots__ = ("x", "y", "vx", "vy", "o")

    def __init__(self, x: float, y: float, o: float = 0.0) -> None:
        self.x, self.y, self.vx, self.vy, self.o = x, y, 0.0, 0.0, o


def bound(value: float, lower: float, upper: float) -> float:
    """gym-goal's ``bound``: clip into [lower, upper]."""
    return lower if value < lower else (upper if value > upper else value)


def norm_angle(angle: float) -> float:
    """gym-goal's ``norm_angle``: into [-pi, pi] by whole turns."""
    while angle > math.pi:
        angle -= 2 * math.pi
    while angle < -math.pi:
        angle += 2 * math.pi
    return angle


class GoalSim:
    """One episode's entities and gym-goal's frame update; the env owns it and supplies the random numbers.

    Args:
        draw_block: Returns the next ``UNIFORM_BLOCK`` uniform doubles in [0, 1) of the env's generator.
    """

    def __init__(self, draw_block: Callable[[], list[float]]) -> None:
        self._draw_block = draw_block
        self._uniforms: list[float] = []  # drawn and not used yet, the next one last
        self.player = Body(0.0, 0.0)
        self.keeper = Body(0.0, 0.0)
        self.ball = Body(0.0, 0.0)

    def discard_uniforms(self) -> None:
        """Forgets the doubles drawn and not used yet (they come from the env's previous generator)."""
        self._uniforms.clear()

    def _uniform(self) -> float:
        """The next uniform double, drawing a block when none is left."""
        uniforms = self._uniforms
        if not uniforms:
            uniforms.extend(reversed(self._draw_block()))  # in place: play holds the list's pop
        return uniforms.pop()

    def reset(self) -> None:
        """gym-goal's reset: player on the left edge at a uniform y facing the goal, ball at its feet."""
        y = -HALF_PITCH_WIDTH + (HALF_PITCH_WIDTH - -HALF_PITCH_WIDTH) * self._uniform()  # Generator.uniform
        angle = math.atan2(0.0 - y, GOAL_LINE - 0.0)
        self.player = Body(0.0, y, angle)
        reach = KICKABLE - START_EPSILON
        self.ball = Body(0.0 + reach * math.cos(angle), y + reach * math.sin(angle))
        kx, ky = keeper_target(self.ball.x, self.ball.y)
        self.keeper = Body(kx, ky, math.atan2(self.ball.y - ky, self.ball.x - kx))

    def state(self) -> tuple[float, ...]:
        """gym-goal's 14 state features."""
        p, k, b = self.player, self.keeper, self.ball
        return (p.x, p.y, p.vx, p.vy, p.o, k.x, k.y, k.vx, k.vy, k.o, b.x, b.y, b.vx, b.vy)

    def goal_distance(self) -> float:
        """gym-goal's Ball.goal_distance: how far the ball is from the goal mouth (the loss reward's size)."""
        return goal_distance(self.ball.x, self.ball.y)

    def play(self, tx: float, ty: float, shot: bool) -> tuple[float, bool, int]:
        """The frames of one action: gym-goal's ``_update`` with the player kicking (or going) to the ball.

        Each frame the player kicks the ball to stop at (tx, ty) (or turns to it or dashes towards it while
        it is not kickable), the keeper moves, all bodies move and collide, and the end is checked. A shot
        lasts until the episode ends, a kick-to also until the ball is kickable and slower than
        ``KICK_TO_SLOW``.

        Returns:
            The last frame's reward, whether the episode ends and the number of frames.
        """
        sqrt, atan2, cos, sin = math.sqrt, math.atan2, math.cos, math.sin
        p, k, b = self.player, self.keeper, self.ball
        px, py, pvx, pvy, po = p.x, p.y, p.vx, p.vy, p.o
        kx, ky, kvx, kvy, ko = k.x, k.y, k.vx, k.vy, k.o
        bx, by, bvx, bvy = b.x, b.y, b.vx, b.vy
        uniforms = self._uniforms
        pop = uniforms.pop
        dx, dy = px - bx, py - by
        ball_distance = sqrt(dx * dx + dy * dy)  # the player's, for kickable
        frames = 0
        while True:
            frames += 1
            # straight off the list when it holds a frame's doubles, else one by one: np_random is drawn from
            # only once the last double is used, so that its state depends on the doubles used alone
            draw = pop if len(uniforms) >= FRAME_DRAWS else self._uniform
            # gym-goal's Player.kick_to
            theta = atan2(by - py, bx - px)  # the ball's bearing
            if ball_distance > KICKABLE:
                facing = po - theta
                if abs(facing) < ANGLE_CLOSE or abs(norm_angle(facing)) < ANGLE_CLOSE:  # rarely a whole turn off
                    # dash(10): Entity.accelerate, unclipped (see the module docstring)
                    theta = (1 + (PLAYER_SPREAD * draw() - PLAYER_RAND)) * po
                    rmax = PLAYER_RAND * sqrt(pvx * pvx + pvy * pvy)
                    pvx += DASH_RATE * cos(theta) + ((rmax + rmax) * draw() - rmax)
                    pvy += DASH_RATE * sin(theta) + ((rmax + rmax) * draw() - rmax)
                else:
                    po = po + norm_angle(theta - po) / (1 + INERTIA_MOMENT * sqrt(pvx * pvx + pvy * pvy))
            else:  # kick the ball to stop at (tx, ty), with less effect off the heading and far from the player
                ax = BALL_LOSS * (tx - px) - bvx
                ay = BALL_LOSS * (ty - py) - bvy
                kick_power = 1 - 0.25 * abs(norm_angle(theta - po)) / math.pi - 0.25 * ball_distance / KICKABLE
                power = sqrt(ax * ax + ay * ay) / (kick_power * BALL.power_rate)
                direction = atan2(ay, ax) - po  # kick_towards: relative to the body
                power = bound(power, MIN_POWER, MAX_POWER) * kick_power
                bvx, bvy = _accelerate(BALL, bvx, bvy, power * BALL.power_rate, po + direction, draw)
            # gym-goal's Goalie.move: go to where the ball will stop, or intercept it if it heads for the goal
            target_x = bx + bvx / BALL_LOSS
            target_y = by + bvy / BALL_LOSS
            rate = FOLLOW_RATE
            if target_x > GOAL_LINE:
                diff_x, diff_y = target_x - bx, target_y - by
                grad = diff_y / diff_x if diff_x != 0.0 else 0.0
                yint = by - grad * bx
                goal_y = grad * PITCH_LENGTH / 2 + yint
                if -KEEPER_REACH <= goal_y <= KEEPER_REACH and grad != 0.0:  # the point of its path nearest the keeper
                    grad2 = -1 / grad
                    yint2 = ky - grad2 * kx
                    target_x = (yint2 - yint) / (grad - grad2)
                    target_y = grad * target_x + yint
                    rate = INTERCEPT_RATE
            ko = atan2(target_y - ky, target_x - kx)
            theta = (1 + (PLAYER_SPREAD * draw() - PLAYER_RAND)) * ko  # Entity.accelerate, unclipped
            rmax = PLAYER_RAND * sqrt(kvx * kvx + kvy * kvy)
            kvx += rate * cos(theta) + ((rmax + rmax) * draw() - rmax)
            kvy += rate * sin(theta) + ((rmax + rmax) * draw() - rmax)
            # every body moves and slows down
            px += pvx
            py += pvy
            pvx *= PLAYER_DECAY
            pvy *= PLAYER_DECAY
            kx += kvx
            ky += kvy
            kvx *= PLAYER_DECAY
            kvy *= PLAYER_DECAY
            bx += bvx
            by += bvy
            bvx *= BALL_DECAY
            bvy *= BALL_DECAY
            # collisions, pair by pair in gym-goal's order (player-keeper, player-ball, keeper-ball): Entity.decollide
            # pushes both apart and reverses both velocities; the distances are kept for the end and kickable
            dx, dy = px - kx, py - ky
            distance = sqrt(dx * dx + dy * dy)
            if distance < PLAYERS_TOUCH:
                px, py, pvx, pvy, kx, ky, kvx, kvy = _decollide(
                    px, py, pvx, pvy, kx, ky, kvx, kvy, (PLAYERS_TOUCH - distance) / 2
                )
            dx, dy = px - bx, py - by
            ball_distance = sqrt(dx * dx + dy * dy)
            if ball_distance < PLAYER_BALL_TOUCH:
                px, py, pvx, pvy, bx, by, bvx, bvy = _decollide(
                    px, py, pvx, pvy, bx, by, bvx, bvy, (PLAYER_BALL_TOUCH - ball_distance) / 2
                )
                ball_distance = _distance(px, py, bx, by)
            dx, dy = kx - bx, ky - by
            keeper_distance = sqrt(dx * dx + dy * dy)
            if keeper_distance < PLAYER_BALL_TOUCH:
                kx, ky, kvx, kvy, bx, by, bvx, bvy = _decollide(
                    kx, ky, kvx, kvy, bx, by, bvx, bvy, (PLAYER_BALL_TOUCH - keeper_distance) / 2
                )
                keeper_distance = _distance(kx, ky, bx, by)
                ball_distance = _distance(px, py, bx, by)
            # the end: a goal, else (the catch draw comes on every such frame, as in gym-goal's can_catch) a
            # catch or the ball out of the field
            if GOAL_LINE <= bx <= NET_BACK and -GOAL_HALF_WIDTH <= by <= GOAL_HALF_WIDTH:
                reward, terminated = GOAL_REWARD, True
                break
            caught = draw() <= CATCH_PROBABILITY and keeper_distance < CATCHABLE
            if caught or not (0.0 <= bx <= GOAL_LINE and -HALF_PITCH_WIDTH <= by <= HALF_PITCH_WIDTH):
                reward, terminated = -goal_distance(bx, by), True
                break
            if not shot and ball_distance <= KICKABLE and sqrt(bvx * bvx + bvy * bvy) <= KICK_TO_SLOW:
                reward, terminated = 0.0, False
                break
        p.x, p.y, p.vx, p.vy, p.o = px, py, pvx, pvy, po
        k.x, k.y, k.vx, k.vy, k.o = kx, ky, kvx, kvy, ko
        b.x, b.y, b.vx, b.vy = bx, by, bvx, bvy
        return reward, terminated, frames


def _accelerate(
    cfg: BodyConfig, vx: float, vy: float, rate: float, theta: float, uniform: Callable[[], float]
) -> tuple[float, float]:
    """gym-goal's Entity.accelerate: the velocity after a noisy push of ``rate`` (power times power rate)."""
    rand = cfg.rand
    theta = (1 + (-rand + (rand - -rand) * uniform())) * theta  # Generator.uniform(-rand, rand)
    rmax = rand * math.sqrt(vx * vx + vy * vy)
    noise_x = -rmax + (rmax - -rmax) * uniform()
    noise_y = -rmax + (rmax - -rmax) * uniform()
    amax, smax = cfg.accel_max, cfg.speed_max
    ax = bound(rate * math.cos(theta) + noise_x, -amax, amax)
    ay = bound(rate * math.sin(theta) + noise_y, -amax, amax)
    return bound(vx + ax, -smax, smax), bound(vy + ay, -smax, smax)


def _decollide(
    ax: float, ay: float, avx: float, avy: float, bx: float, by: float, bvx: float, bvy: float, shift: float
) -> tuple[float, float, float, float, float, float, float, float]:
    """gym-goal's Entity.decollide of two bodies: each pushed ``shift`` (half the overlap) away from the other,
    both velocities reversed; returns a's position and velocity, then b's."""
    theta1 = math.atan2(by - ay, bx - ax)
    theta2 = math.atan2(ay - by, ax - bx)
    return (
        ax + shift * math.cos(theta2), ay + shift * math.sin(theta2), -avx, -avy,
        bx + shift * math.cos(theta1), by + shift * math.sin(theta1), -bvx, -bvy,
    )  # fmt: skip


def _distance(ax: float, ay: float, bx: float, by: float) -> float:
    dx, dy = ax - bx, ay - by
    return math.sqrt(dx * dx + dy * dy)


def goal_distance(x: float, y: float) -> float:
    """gym-goal's Ball.goal_distance for a ball at (x, y)."""
    if x < GOAL_LINE:
        if y < -GOAL_HALF_WIDTH or y > GOAL_HALF_WIDTH:  # from the nearer post
            dx, dy = x - GOAL_LINE, y - math.copysign(GOAL_HALF_WIDTH, y)
            return math.sqrt(dx * dx + dy * dy)
        return GOAL_LINE - x
    if y < -GOAL_HALF_WIDTH:
        return GOAL_HALF_WIDTH - y
    if y > GOAL_HALF_WIDTH:
        return y - GOAL_HALF_WIDTH
    return 0.0


def keeper_target(ball_x: float, ball_y: float) -> tuple[float, float]:
    """gym-goal's ``_keeper_target``: the keeper's start on the ball-to-goal-centre line, in the goal area."""
    grad = -ball_y / (PITCH_LENGTH / 2 - ball_x)
    yint = ball_y - grad * ball_x
    if ball_x < GOAL_LINE - GOAL_AREA_LENGTH:
        x = ball_x
    elif ball_y < -GOAL_AREA_HALF_WIDTH:
        x = (-GOAL_AREA_HALF_WIDTH - yint) / grad
    else:
        x = (GOAL_AREA_HALF_WIDTH - yint) / grad
    x = bound(x, GOAL_LINE - GOAL_AREA_LENGTH, GOAL_LINE)
    return x, bound(grad * x + yint, -GOAL_AREA_HALF_WIDTH, GOAL_AREA_HALF_WIDTH)
