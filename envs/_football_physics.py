"""Pymunk world shared by the Football envs: one player, one ball, two goal posts, walls.

RoboCup-like (rcssserver) mechanics on a pymunk ``Space``. Every velocity in this module's public
attributes is in metres **per step** (one step is ``STEP_SECONDS`` = 0.1 s); pymunk works in m/s, so
velocities are multiplied by ``STEPS_PER_SECOND`` on the way in and divided on the way out.

One step, as in rcssserver:

1. the command changes the velocities: DASH adds ``power * DASH_POWER_RATE`` m/step to the player's
   velocity along ``heading + direction`` (speed capped at ``PLAYER_SPEED_MAX``); TURN adds ``direction``
   to the heading; KICK, when the ball is kickable, adds the effective kick power to the ball's velocity
   (speed capped at ``BALL_SPEED_MAX``);
2. pymunk moves both bodies for 0.1 s with those velocities and resolves the contacts
   (player-ball, ball-posts, player-posts, both with the walls);
3. the velocities decay: player x ``PLAYER_DECAY``, ball x ``BALL_DECAY``.

Tunnelling: pymunk has no continuous collision detection (a 3 m/step ball would jump over a post), so
when a contact is possible in a step (a cheap distance bound says so) the step is cut at every impact:
the time of first contact of the straight-line motions of player-ball, ball-posts, player-posts and
either body with the walls is solved for, pymunk steps to just past it (``IMPACT_OVERLAP``) and resolves
the contact with the true normal, and the rest of the step is simulated the same way. After each such
substep the contacts are dropped (pymunk would warm-start a persisting contact with its last impulse
scaled by the ratio of two substeps' lengths, which throws a trapped ball off the player at many m/s).
When no contact is possible (the common case), one pymunk step is exact.
"""

from __future__ import annotations

import math

import pymunk

STEP_SECONDS = 0.1
STEPS_PER_SECOND = 10.0

PITCH_LENGTH = 52.5  # half pitch: x in [0, 52.5], goal line at x = 52.5
PITCH_HALF_WIDTH = 34.0  # y in [-34, 34]
GOAL_LINE_X = PITCH_LENGTH
GOAL_HALF_WIDTH = 7.01  # post centres at (52.5, +-7.01)
POST_RADIUS = 0.06  # rcssserver's goal post radius
WALL_MARGIN = 5.0  # the player (and a dead ball) is held inside walls this far beyond the lines
WALL_RADIUS = 5.0  # walls this thick: no body's step (<= 4 m) reaches their centre line
WALL_X_MIN, WALL_X_MAX = -WALL_MARGIN, PITCH_LENGTH + WALL_MARGIN
WALL_Y_MAX = PITCH_HALF_WIDTH + WALL_MARGIN

PLAYER_RADIUS = 0.3
PLAYER_MASS = 70.0
PLAYER_DECAY = 0.4
PLAYER_SPEED_MAX = 1.0  # m/step; with DASH_POWER_RATE a steady DASH(100) reaches it
DASH_POWER_RATE = 0.006  # m/step of velocity per unit of power

BALL_RADIUS = 0.11
BALL_MASS = 0.43
BALL_DECAY = 0.94
BALL_SPEED_MAX = 3.0  # m/step
KICK_POWER_RATE = 0.03  # an ideal KICK(100) gives 3 m/step
KICKABLE_MARGIN = 0.7  # the ball is kickable while the gap between the two surfaces is <= this
KICK_ANGLE_FALLOFF = 0.25  # effective power loses this fraction for a ball straight behind the body
KICK_DIST_FALLOFF = 0.25  # ... and this fraction for a ball at the edge of the kickable area

POST_ELASTICITY = 0.5  # ball off a post; player-ball contacts are inelastic (the player traps the ball)
WALL_ELASTICITY = 0.5
STOP_SPEED = 1e-4  # m/step: slower bodies are stopped (saves pymunk calls for a ball at rest)
MAX_SUBSTEPS = 16  # impacts resolved exactly per step; the rest of a step after that is one substep
IMPACT_OVERLAP = 0.002  # m: a substep ends this far past the computed impact
CLOSING_SPEED = 1e-6  # relative speed (m/step per m of radius) below which a pair is not closing
CONTACT_MARGIN = 0.01  # m added to the distance bounds that decide whether to look for impacts
COLLISION_SLOP = 0.001  # m of allowed overlap; pymunk's default (0.1) is most of a post

_R_PLAYER_BALL = PLAYER_RADIUS + BALL_RADIUS
_R_BALL_POST = BALL_RADIUS + POST_RADIUS
_R_PLAYER_POST = PLAYER_RADIUS + POST_RADIUS
POSTS = ((GOAL_LINE_X, GOAL_HALF_WIDTH), (GOAL_LINE_X, -GOAL_HALF_WIDTH))


def wrap_angle(angle: float) -> float:
    """Wrap an angle in radians to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def effective_kick_power(power: float, ball_angle: float, gap: float) -> float:
    """rcssserver's kick: ``power * KICK_POWER_RATE`` less a share for the ball's angle off the body's
    heading (radians) and for the gap between the surfaces (m), in m/step."""
    off_heading = abs(wrap_angle(ball_angle)) / math.pi
    gap = max(0.0, gap) / KICKABLE_MARGIN
    return power * KICK_POWER_RATE * (1.0 - KICK_ANGLE_FALLOFF * off_heading - KICK_DIST_FALLOFF * gap)


def aim_kick(ux: float, uy: float, vx: float, vy: float, power: float) -> float:
    """World direction (radians) of a kick of size ``power`` that sends a ball moving at ``(vx, vy)``
    along the unit vector ``(ux, uy)``: solves ``|s*u - v| = power`` for the largest ``s``; when no
    kick of that size can turn the ball onto the line, kicks along ``u``."""
    along = ux * vx + uy * vy
    disc = along * along - (vx * vx + vy * vy) + power * power
    if disc < 0.0:
        return math.atan2(uy, ux)
    s = along + math.sqrt(disc)
    return math.atan2(s * uy - vy, s * ux - vx)


class FootballPhysics:
    """The pymunk world and the RoboCup-like commands.

    The state is mirrored in plain floats, read back from pymunk after each step: ``px, py`` and
    ``bx, by`` (positions, m), ``pvx, pvy`` and ``bvx, bvy`` (velocities after the decay, m/step, i.e. the
    motion of the next step unless a command changes it), ``heading`` (radians, [-pi, pi)).
    """

    def __init__(self) -> None:
        space = pymunk.Space()
        space.collision_slop = COLLISION_SLOP
        static = space.static_body
        for x, y in POSTS:
            post = pymunk.Circle(static, POST_RADIUS, (x, y))
            post.elasticity, post.friction = POST_ELASTICITY, 0.0
            space.add(post)
        # centre lines of the walls sit WALL_RADIUS outside the playable box
        x0, x1 = WALL_X_MIN - WALL_RADIUS, WALL_X_MAX + WALL_RADIUS
        y1 = WALL_Y_MAX + WALL_RADIUS
        for a, b in (((x0, -y1), (x1, -y1)), ((x1, -y1), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, -y1))):
            wall = pymunk.Segment(static, a, b, WALL_RADIUS)
            wall.elasticity, wall.friction = WALL_ELASTICITY, 0.0
            space.add(wall)
        # infinite moments: the bodies never spin; the player's heading is kept here, not in pymunk
        self._player = pymunk.Body(PLAYER_MASS, math.inf)
        self._player_shape = pymunk.Circle(self._player, PLAYER_RADIUS)
        self._ball = pymunk.Body(BALL_MASS, math.inf)
        self._ball_shape = pymunk.Circle(self._ball, BALL_RADIUS)
        # pair elasticity is the product: player 0 makes player-ball and player-post contacts inelastic
        self._player_shape.elasticity, self._player_shape.friction = 0.0, 0.0
        self._ball_shape.elasticity, self._ball_shape.friction = 1.0, 0.0
        space.add(self._player, self._player_shape, self._ball, self._ball_shape)
        self._dynamic_shapes = (self._player_shape, self._ball_shape)
        self.space = space
        self.px = self.py = self.pvx = self.pvy = self.heading = 0.0
        self.bx = self.by = self.bvx = self.bvy = 0.0
        self.last_substeps = 1  # pymunk steps taken in the last step (diagnostics)
        self._ball_still = True  # pymunk's ball velocity is (0, 0), so it need not be written

    def reset(self, player_xy: tuple[float, float], heading: float, ball_xy: tuple[float, float]) -> None:
        """Place both bodies at rest."""
        # removing and re-adding the bodies drops pymunk's cached contacts (warm starts), so that a
        # reset world is the same as a fresh one and episodes are deterministic under a seed
        dynamic = (self._player, self._player_shape, self._ball, self._ball_shape)
        self.space.remove(*dynamic)
        self.px, self.py = float(player_xy[0]), float(player_xy[1])
        self.bx, self.by = float(ball_xy[0]), float(ball_xy[1])
        self.pvx = self.pvy = self.bvx = self.bvy = 0.0
        self.heading = wrap_angle(float(heading))
        self._player.position, self._player.velocity = (self.px, self.py), (0.0, 0.0)
        self._ball.position, self._ball.velocity = (self.bx, self.by), (0.0, 0.0)
        self.space.add(*dynamic)
        self._ball_still = True

    # commands -----------------------------------------------------------------------------------

    def dash(self, power: float, direction_deg: float) -> None:
        """Accelerate the player along ``heading + direction`` by ``power * DASH_POWER_RATE`` m/step."""
        angle = self.heading + math.radians(direction_deg)
        accel = power * DASH_POWER_RATE
        self.pvx, self.pvy = _capped(
            self.pvx + accel * math.cos(angle), self.pvy + accel * math.sin(angle), PLAYER_SPEED_MAX
        )

    def turn(self, direction_deg: float) -> None:
        """Turn the body by ``direction`` degrees (counter-clockwise positive)."""
        self.heading = wrap_angle(self.heading + math.radians(direction_deg))

    def ball_gap(self) -> float:
        """Distance between the surfaces of player and ball (m)."""
        return math.hypot(self.bx - self.px, self.by - self.py) - _R_PLAYER_BALL

    def kickable(self) -> bool:
        """Whether the ball is within the kickable margin."""
        return self.ball_gap() <= KICKABLE_MARGIN

    def effective_kick_power(self, power: float) -> float:
        """The ball's change of speed (m/step) that a kick of ``power`` gives now."""
        ball_angle = math.atan2(self.by - self.py, self.bx - self.px) - self.heading
        return effective_kick_power(power, ball_angle, self.ball_gap())

    def kick(self, power: float, direction_deg: float) -> bool:
        """Kick along ``heading + direction`` if the ball is kickable; returns whether it was."""
        if not self.kickable():
            return False
        self._kick_world(self.effective_kick_power(power), self.heading + math.radians(direction_deg))
        return True

    def shoot_at(self, x: float, y: float, power: float) -> bool:
        """Kick so that the ball then moves straight at ``(x, y)`` (the kick compensates the ball's
        current velocity); returns whether the ball was kickable."""
        if not self.kickable():
            return False
        eff = self.effective_kick_power(power)
        dx, dy = x - self.bx, y - self.by
        dist = math.hypot(dx, dy)
        self._kick_world(eff, aim_kick(dx / dist, dy / dist, self.bvx, self.bvy, eff))
        return True

    def _kick_world(self, accel: float, angle: float) -> None:
        self.bvx, self.bvy = _capped(
            self.bvx + accel * math.cos(angle), self.bvy + accel * math.sin(angle), BALL_SPEED_MAX
        )

    # simulation ---------------------------------------------------------------------------------

    def advance(self) -> None:
        """Move the world on by one step (0.1 s) and decay the velocities."""
        player, ball = self._player, self._ball
        player.velocity = (self.pvx * STEPS_PER_SECOND, self.pvy * STEPS_PER_SECOND)
        ball_moving = self.bvx != 0.0 or self.bvy != 0.0
        if ball_moving or not self._ball_still:
            ball.velocity = (self.bvx * STEPS_PER_SECOND, self.bvy * STEPS_PER_SECOND)
        self.last_substeps = 1
        if not self._may_touch():
            # no contact possible: one pymunk step, velocities unchanged, a body at rest stays put
            self.space.step(STEP_SECONDS)
            if self.pvx != 0.0 or self.pvy != 0.0:
                self.px, self.py = player.position
            if ball_moving:
                self.bx, self.by = ball.position
            self._ball_still = not ball_moving
        else:
            # end a substep just after each impact (see the module docstring)
            remaining = 1.0  # fraction of the step still to simulate
            while remaining > 0.0:
                t = self._first_impact(remaining) if self.last_substeps < MAX_SUBSTEPS else None
                fraction = remaining if t is None else t
                self.space.step(fraction * STEP_SECONDS)
                # drop the contacts, so that each is solved afresh: no warm start across uneven substeps
                self.space.remove(*self._dynamic_shapes)
                self.space.add(*self._dynamic_shapes)
                self._read_state()
                remaining -= fraction
                if t is None:
                    break
                self.last_substeps += 1
            # rcssserver caps speeds every cycle; here contacts can exceed them (a ball squeezed
            # between the player and a post shoots out sideways)
            self.pvx, self.pvy = _capped(self.pvx, self.pvy, PLAYER_SPEED_MAX)
            self.bvx, self.bvy = _capped(self.bvx, self.bvy, BALL_SPEED_MAX)
        self.pvx, self.pvy = _decayed(self.pvx, self.pvy, PLAYER_DECAY)
        self.bvx, self.bvy = _decayed(self.bvx, self.bvy, BALL_DECAY)

    def _read_state(self) -> None:
        self.px, self.py = self._player.position
        self.bx, self.by = self._ball.position
        vx, vy = self._player.velocity
        self.pvx, self.pvy = vx / STEPS_PER_SECOND, vy / STEPS_PER_SECOND
        vx, vy = self._ball.velocity
        self.bvx, self.bvy = vx / STEPS_PER_SECOND, vy / STEPS_PER_SECOND
        self._ball_still = vx == 0.0 and vy == 0.0

    def _may_touch(self) -> bool:
        """Conservative test: can any two shapes touch during this step (distance bounds)?"""
        tp = math.hypot(self.pvx, self.pvy)  # the player's travel in this step (m)
        tb = math.hypot(self.bvx, self.bvy) + tp  # bound on the ball's: the player may push it
        px, py, bx, by = self.px, self.py, self.bx, self.by
        if math.hypot(bx - px, by - py) < _R_PLAYER_BALL + tb + tp + CONTACT_MARGIN:
            return True
        reach_b, reach_p = BALL_RADIUS + tb, PLAYER_RADIUS + tp
        if (
            min(bx - WALL_X_MIN, WALL_X_MAX - bx, WALL_Y_MAX - abs(by)) < reach_b
            or min(px - WALL_X_MIN, WALL_X_MAX - px, WALL_Y_MAX - abs(py)) < reach_p
        ):
            return True
        if max(bx + reach_b, px + reach_p) < GOAL_LINE_X - POST_RADIUS - CONTACT_MARGIN:
            return False  # both short of the posts (the common case)
        for x, y in POSTS:
            if math.hypot(bx - x, by - y) < _R_BALL_POST + tb + CONTACT_MARGIN:
                return True
            if math.hypot(px - x, py - y) < _R_PLAYER_POST + tp + CONTACT_MARGIN:
                return True
        return False

    def _first_impact(self, horizon: float) -> float | None:
        """Fraction of the step after which to stop so that pymunk sees the next impact among
        player-ball, ball-posts, player-posts and either with the walls (straight-line motion), or None
        before ``horizon``."""
        px, py, bx, by = self.px, self.py, self.bx, self.by
        pvx, pvy, bvx, bvy = self.pvx, self.pvy, self.bvx, self.bvy
        (ax, ay), (cx, cy) = POSTS
        times = (
            _impact(bx - px, by - py, bvx - pvx, bvy - pvy, _R_PLAYER_BALL, horizon),
            _impact(bx - ax, by - ay, bvx, bvy, _R_BALL_POST, horizon),
            _impact(bx - cx, by - cy, bvx, bvy, _R_BALL_POST, horizon),
            _impact(px - ax, py - ay, pvx, pvy, _R_PLAYER_POST, horizon),
            _impact(px - cx, py - cy, pvx, pvy, _R_PLAYER_POST, horizon),
            _wall_impact(px, py, pvx, pvy, PLAYER_RADIUS, horizon),
            _wall_impact(bx, by, bvx, bvy, BALL_RADIUS, horizon),
        )
        return min((t for t in times if t is not None), default=None)


def _wall_impact(x: float, y: float, vx: float, vy: float, radius: float, horizon: float) -> float | None:
    """Like :func:`_impact`, for a circle moving toward the inner faces of the walls."""
    times = []
    for gap, v in (
        (WALL_X_MAX - radius - x, vx),
        (x - radius - WALL_X_MIN, -vx),
        (WALL_Y_MAX - radius - y, vy),
        (y + WALL_Y_MAX - radius, -vy),
    ):
        if v > CLOSING_SPEED and gap < v * horizon:
            times.append(min(horizon, max(0.0, gap / v) + IMPACT_OVERLAP / v))
    return min(times, default=None)


def _impact(rx: float, ry: float, wx: float, wy: float, radius: float, horizon: float) -> float | None:
    """For two circles at relative position r closing with relative travel w per step: the fraction
    of the step just past first contact (by ``IMPACT_OVERLAP`` metres, so that pymunk's discrete test
    finds it), capped at ``horizon``; None when they do not meet before ``horizon``."""
    rw = rx * wx + ry * wy
    if rw >= -CLOSING_SPEED * radius:  # not closing (or too slowly to matter)
        return None
    ww = wx * wx + wy * wy
    c = rx * rx + ry * ry - radius * radius
    disc = rw * rw - ww * c
    if disc < 0.0:
        return None
    t = max(0.0, (-rw - math.sqrt(disc)) / ww)
    if t >= horizon:
        return None
    return min(horizon, t + IMPACT_OVERLAP / math.sqrt(ww))


def _capped(vx: float, vy: float, vmax: float) -> tuple[float, float]:
    speed = math.hypot(vx, vy)
    if speed > vmax:
        return vx * vmax / speed, vy * vmax / speed
    return vx, vy


def _decayed(vx: float, vy: float, decay: float) -> tuple[float, float]:
    vx, vy = vx * decay, vy * decay
    if vx * vx + vy * vy < STOP_SPEED * STOP_SPEED:
        return 0.0, 0.0
    return vx, vy
