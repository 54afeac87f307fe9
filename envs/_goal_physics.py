"""The Robot Soccer Goal simulation of cycraig/gym-goal (player, keeper, ball), frame by frame.

Shared by ``Goal-v0`` and ``HardGoal-v0``, which differ only in how an action maps onto gym-goal's two
behaviours, KICK-TO and SHOOT-GOAL. Constants and equations are gym-goal's (``gym_goal/envs/config.py``,
``goal_env.py``, ``util.py`` at commit 8e142be), from the RoboCup soccer server manual 7.07. Random numbers
come from the env's ``np_random``, uniform doubles drawn in blocks and used in gym-goal's order, so that a
seed gives gym-goal's trajectory when its generator is seeded alike.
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


class Body:
    """Position, velocity and orientation of one entity, with its config."""

    __slots__ = ("cfg", "x", "y", "vx", "vy", "o")

    def __init__(self, cfg: BodyConfig, x: float, y: float, o: float = 0.0) -> None:
        self.cfg = cfg
        self.x, self.y, self.vx, self.vy, self.o = x, y, 0.0, 0.0, o

    def speed(self) -> float:
        """The norm of the velocity."""
        return math.sqrt(self.vx * self.vx + self.vy * self.vy)

    def distance(self, other: Body) -> float:
        """Euclidean distance between the centres."""
        dx, dy = self.x - other.x, self.y - other.y
        return math.sqrt(dx * dx + dy * dy)

    def angle_to(self, x: float, y: float) -> float:
        """Bearing of the point (x, y) from this body."""
        return math.atan2(y - self.y, x - self.x)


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


def angle_close(a: float, b: float) -> bool:
    """Angles within pi/8 of each other."""
    return abs(norm_angle(a - b)) < math.pi / 8


class GoalSim:
    """One episode's entities and gym-goal's frame update; the env owns it and supplies the random numbers.

    Args:
        uniform: Returns the next uniform double in [0, 1) of the env's generator.
    """

    def __init__(self, uniform: Callable[[], float]) -> None:
        self._uniform = uniform
        self.player = Body(PLAYER, 0.0, 0.0)
        self.keeper = Body(PLAYER, 0.0, 0.0)
        self.ball = Body(BALL, 0.0, 0.0)

    def reset(self) -> None:
        """gym-goal's reset: player on the left edge at a uniform y facing the goal, ball at its feet."""
        y = self._rand(-PITCH_WIDTH / 2, PITCH_WIDTH / 2)
        angle = math.atan2(0.0 - y, GOAL_LINE - 0.0)
        self.player = Body(PLAYER, 0.0, y, angle)
        reach = KICKABLE - START_EPSILON
        self.ball = Body(BALL, 0.0 + reach * math.cos(angle), y + reach * math.sin(angle))
        kx, ky = keeper_target(self.ball.x, self.ball.y)
        self.keeper = Body(PLAYER, kx, ky, math.atan2(self.ball.y - ky, self.ball.x - kx))

    def _rand(self, low: float, high: float) -> float:
        """numpy's Generator.uniform(low, high) from the next double."""
        return low + (high - low) * self._uniform()

    def state(self) -> tuple[float, ...]:
        """gym-goal's 14 state features."""
        p, k, b = self.player, self.keeper, self.ball
        return (p.x, p.y, p.vx, p.vy, p.o, k.x, k.y, k.vx, k.vy, k.o, b.x, b.y, b.vx, b.vy)

    def frame(self, kick_x: float, kick_y: float) -> tuple[float, bool]:
        """One frame of gym-goal's ``_update`` with the player kicking (or going) to the ball towards a target.

        Returns:
            The frame's reward and whether the episode ends.
        """
        self._kick_to(kick_x, kick_y)
        self._keeper_move()
        for body in (self.player, self.keeper, self.ball):
            body.x += body.vx
            body.y += body.vy
            body.vx *= body.cfg.decay
            body.vy *= body.cfg.decay
        bodies = (self.player, self.keeper, self.ball)
        for i in range(3):
            for j in range(i + 1, 3):
                if bodies[i].distance(bodies[j]) < bodies[i].cfg.size + bodies[j].cfg.size:
                    _decollide(bodies[i], bodies[j])
        return self._terminal()

    def kickable(self) -> bool:
        """The player can kick the ball."""
        return self.player.distance(self.ball) <= KICKABLE

    def goal_distance(self) -> float:
        """gym-goal's Ball.goal_distance: how far the ball is from the goal mouth (the loss reward's size)."""
        x, y = self.ball.x, self.ball.y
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

    def in_net(self) -> bool:
        """The ball is inside the net (a goal)."""
        x, y = self.ball.x, self.ball.y
        return GOAL_LINE <= x <= GOAL_LINE + GOAL_DEPTH and -GOAL_HALF_WIDTH <= y <= GOAL_HALF_WIDTH

    def _terminal(self) -> tuple[float, bool]:
        if self.in_net():
            return GOAL_REWARD, True
        # the catch draw comes first and happens on every frame without a goal, as in gym-goal's can_catch
        caught = self._uniform() <= CATCH_PROBABILITY and self.keeper.distance(self.ball) < CATCHABLE
        x, y = self.ball.x, self.ball.y
        in_field = 0.0 <= x <= GOAL_LINE and -PITCH_WIDTH / 2 <= y <= PITCH_WIDTH / 2
        if caught or not in_field:
            return -self.goal_distance(), True
        return 0.0, False

    def _accelerate(self, body: Body, power: float, theta: float) -> None:
        """gym-goal's Entity.accelerate: a noisy push of ``power`` towards ``theta``, clipped."""
        cfg = body.cfg
        theta = (1 + self._rand(-cfg.rand, cfg.rand)) * theta
        rmax = cfg.rand * body.speed()
        noise_x = self._rand(-rmax, rmax)
        noise_y = self._rand(-rmax, rmax)
        rate = power * cfg.power_rate
        ax = bound(rate * math.cos(theta) + noise_x, -cfg.accel_max, cfg.accel_max)
        ay = bound(rate * math.sin(theta) + noise_y, -cfg.accel_max, cfg.accel_max)
        body.vx = bound(body.vx + ax, -cfg.speed_max, cfg.speed_max)
        body.vy = bound(body.vy + ay, -cfg.speed_max, cfg.speed_max)

    def _kick_power(self) -> float:
        """Kick effectiveness: less for a ball off the player's heading or far from it."""
        p = self.player
        dir_diff = abs(norm_angle(p.angle_to(self.ball.x, self.ball.y) - p.o))
        return 1 - 0.25 * dir_diff / math.pi - 0.25 * p.distance(self.ball) / KICKABLE

    def _turn(self, angle: float) -> None:
        p = self.player
        p.o = p.o + norm_angle(angle) / (1 + INERTIA_MOMENT * p.speed())

    def _kick_to(self, tx: float, ty: float) -> None:
        """gym-goal's Player.kick_to: to the ball if not kickable, else kick it to stop at (tx, ty)."""
        p, b = self.player, self.ball
        if not self.kickable():
            theta = p.angle_to(b.x, b.y)
            if not angle_close(p.o, theta):
                self._turn(theta - p.o)
            else:  # not kickable, so dash(10)
                self._accelerate(p, 10.0, p.o)
            return
        ax = (1 - BALL.decay) * (tx - p.x) - b.vx
        ay = (1 - BALL.decay) * (ty - p.y) - b.vy
        power = math.sqrt(ax * ax + ay * ay) / (self._kick_power() * BALL.power_rate)
        direction = math.atan2(ay, ax) - p.o  # kick_towards: relative to the body
        power = bound(power, MIN_POWER, MAX_POWER) * self._kick_power()
        self._accelerate(b, power, p.o + direction)

    def _keeper_move(self) -> None:
        """gym-goal's Goalie.move: intercept a ball heading for the goal, else go to where it will stop."""
        k, b = self.keeper, self.ball
        end_x = b.x + b.vx / (1 - BALL.decay)
        end_y = b.y + b.vy / (1 - BALL.decay)
        diff_x, diff_y = end_x - b.x, end_y - b.y
        grad = diff_y / diff_x if diff_x != 0.0 else 0.0
        yint = b.y - grad * b.x
        goal_y = grad * PITCH_LENGTH / 2 + yint
        reach = GOAL_HALF_WIDTH + CATCHABLE
        if end_x > GOAL_LINE and -reach <= goal_y <= reach and grad != 0.0:
            grad2 = -1 / grad
            yint2 = k.y - grad2 * k.x
            target_x = (yint2 - yint) / (grad - grad2)
            target_y = grad * target_x + yint
            self._accelerate(k, 20.0, k.angle_to(target_x, target_y))
            k.o = k.angle_to(target_x, target_y)
        else:
            k.o = k.angle_to(end_x, end_y)
            self._accelerate(k, 8.0, k.angle_to(end_x, end_y))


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


def _decollide(a: Body, b: Body) -> None:
    """gym-goal's Entity.decollide: push both apart by half the overlap each and reverse both velocities."""
    overlap = (a.cfg.size + b.cfg.size - a.distance(b)) / 2
    theta1 = a.angle_to(b.x, b.y)
    theta2 = b.angle_to(a.x, a.y)
    a.x += overlap * math.cos(theta2)
    a.y += overlap * math.sin(theta2)
    b.x += overlap * math.cos(theta1)
    b.y += overlap * math.sin(theta1)
    a.vx, a.vy, b.vx, b.vy = -a.vx, -a.vy, -b.vx, -b.vy
