"""Hard Move (Li et al., ICLR 2022): n actuators, each on or off, push a point to a target; 2^n actions."""

from __future__ import annotations

import math
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._canvas import ACTION_RGB, AGENT_RGB, BORDER_RGB, HIT_RGB, TARGET_RGB, TEXT_RGB, CanvasRenderMixin

# HyAR's particle world (RL_with_Action_Representation/HyAR/multiagent: core.py World and Agent, environment.py
# _set_action1 with code 8, scenarios/simple_move_4_direction_v1.py) and its training loop (max_steps 30)
N_ACTUATORS = 4  # HyAR's default --action_n_dim; the papers report n = 4, 6, 8, 10
DT = 0.1  # World.dt
DAMPING = 0.25  # World.damping: velocity *= 1 - DAMPING before the force acts
MASS = 1.0  # Entity.initial_mass
FORCE_SCALE = 2.0  # force = motion * parameter * 2.0
TARGET_DISTANCE = 0.2  # Agent.target_distance: a win within this of the target
TARGET_BONUS = 20.0  # added to the reward -distance^2 on a win
MAX_STEPS = 30  # HyAR's episodes last at most 30 steps (the registration's TimeLimit)
FIELD_HALF = 1.0  # agent and target start uniformly in [-1, 1]^2; nothing bounds the agent afterwards
DIRECTION_DECIMALS = 3  # HyAR rounds each actuator's direction (cos, sin) to 3 decimals
RENDER_PX_PER_UNIT = 120
FIELD_X = FIELD_Y = (-2.0, 2.0)  # the drawn area
AGENT_DRAW_RADIUS = 0.05  # Entity.size (drawing only: nothing collides)


def motions(n_actuators: int) -> np.ndarray:
    """HyAR's ``get_action_motions``: the unit-scaled push of each of the ``2^n`` on/off combinations.

    Actuator i pushes along angle ``2·pi·i / n`` (cos and sin rounded to 3 decimals); option a switches on
    actuator i when bit ``n - 1 - i`` of a is set (HyAR's ``binaryEncoding``: the first actuator is the most
    significant bit); its motion is the sum of the pushes of the actuators on, divided by the largest norm
    of any combination.

    Args:
        n_actuators: The number of actuators n.

    Returns:
        ``(2^n, 2)`` float64 motions, computed with HyAR's numpy operations so that they are bit for bit its.
    """
    angles = np.linspace(0, 2 * np.pi, n_actuators + 1)
    cos = np.around(np.cos(angles)[:-1], decimals=DIRECTION_DECIMALS)
    sin = np.around(np.sin(angles)[:-1], decimals=DIRECTION_DECIMALS)
    movement = np.vstack((cos, sin)).T
    table = np.zeros((2**n_actuators, 2))
    for index in range(2**n_actuators):
        bits = np.array([(index >> (n_actuators - 1 - i)) & 1 for i in range(n_actuators)], dtype=np.float64)
        table[index] = np.dot(bits, movement)
    return table / np.max(np.linalg.norm(table, ord=2, axis=-1))


def option_name(index: int, n_actuators: int) -> str:
    """The tree's name of option ``index``: ``"on_"`` and the on/off bits, the first actuator first."""
    return "on_" + format(index, f"0{n_actuators}b")


def tree_name(n_actuators: int, factored: bool = False) -> str:
    """The bundled tree of an actuator count: ``hard_move`` (n = 4), ``hard_move_6``, ``hard_move_factored``, ..."""
    name = "hard_move_factored" if factored else "hard_move"
    return name if n_actuators == N_ACTUATORS else f"{name}_{n_actuators}"


def flat_tree_yaml(n_actuators: int) -> str:
    """The YAML of the flat tree HyAR's agents act in: 2^n options, each with its own force in [-1, 1]."""
    lines = [
        f"# Hard Move, n = {n_actuators} (HyAR, Li et al. 2022): one option per on/off combination of the",
        "# actuators, each with its own force (hierac_envs.hard_move); written by flat_tree_yaml.",
        f"name: {tree_name(n_actuators)}",
        "root:",
        "  kind: discrete",
        "  name: action",
        "  options:",
    ]
    for index in range(2**n_actuators):
        lines.append(f"    {option_name(index, n_actuators)}: {{kind: continuous, params: {{force: [-1.0, 1.0]}}}}")
    return "\n".join(lines) + "\n"


def factored_tree_yaml(n_actuators: int) -> str:
    """The YAML of the factored tree: a product node, per actuator a choice of idle (off) or push (on, a force).

    The options are not named off/on, which YAML 1.1 reads as booleans.
    """
    lines = [
        f"# Hard Move, n = {n_actuators}, factored: every actuator at once switches off, or on with its own",
        "# force (hierac_envs.hard_move.HardMoveFactoredEnv); written by factored_tree_yaml.",
        f"name: {tree_name(n_actuators, factored=True)}",
        "root:",
        "  kind: product",
        "  name: actuators",
        "  children:",
    ]
    for i in range(n_actuators):
        lines.append(f"    actuator_{i}:")
        lines.append("      kind: discrete")
        lines.append(f"      name: actuator_{i}")
        push = f"{{kind: continuous, name: force_{i}, params: {{force: [-1.0, 1.0]}}}}"
        lines.append(f"      options: {{idle: null, push: {push}}}")
    return "\n".join(lines) + "\n"


class HardMoveEnv(CanvasRenderMixin, gym.Env):
    """Push a point to a target with n actuators, each on or off; the chosen combination takes one force.

    ## Description

    HyAR's Hard Move (Li et al., ICLR 2022; TJU-DRL-LAB/self-supervised-rl commit ece9562,
    ``RL_with_Action_Representation/HyAR``: the particle world of ``multiagent/``, scenario
    ``simple_move_4_direction_v1``, action code 8, and the 30-step episodes of ``Raw_RL/main_hard_move_*.py``).
    n actuators point in the directions ``2·pi·i / n``; an action switches a combination of them on and
    sets one force for it, so there are 2^n discrete options, each with one continuous parameter.

    ## Action Space

    The ``OneOf`` of ``action_trees/hard_move.yaml`` (n = 4; ``hard_move_<n>.yaml``): ``(option, [force])``, option in
    ``0 .. 2^n - 1`` (its bits, most significant first, switch actuators 0 .. n-1 on) and force in [-1, 1].
    The push is ``2·force·motion[option]`` (:func:`motions`: the sum of the directions switched on, scaled so
    that the largest combination has norm 1); ``force < 0`` pushes the other way, as in HyAR. The force is
    clipped into [-1, 1] (HyAR's agents emit it in that range) and used in float64.

    ## Observation Space

    ``Box(4,)`` float32, HyAR's: the agent's velocity (x, y), then the target's position relative to the agent.
    The velocity stays within 0.8 in each coordinate; the relative position within ``2 + 0.08·max_steps``.

    ## Rewards

    HyAR's: ``−d²`` per step, d the distance to the target after the move, plus 20 when d ≤ 0.2.

    ## Starting State

    Agent and target uniform in [-1, 1]² (agent first), agent at rest. HyAR draws them from numpy's global
    generator; here they come from ``np_random``.

    ## Episode End

    Terminated when d ≤ 0.2 (``info["success"] = True``; HyAR's loop ends an episode on a reward above 4,
    which only the bonus gives); truncated at 30 steps by the registration's ``TimeLimit`` (HyAR's
    ``max_steps``; nothing else ends an episode, the agent may leave [-1, 1]²).

    ## Arguments

    ``gymnasium.make("hierac_envs/HardMove-v0", n_actuators=4, max_steps=30, render_mode=None)``; the ids
    ``HardMove6-v0``, ``HardMove8-v0`` and ``HardMove10-v0`` set n. ``max_steps`` (keep it equal to the
    TimeLimit) sets the observation's bounds. ``render_mode`` is ``"rgb_array"`` (the field, target area,
    agent with its velocity and last push) or ``"human"``. ``info`` holds ``success`` and ``distance``.

    Over 200 seeded episodes (``python benchmarks/success_rates.py``): :func:`heuristic` wins 97.5% at
    n = 4, 99.5% at 6, 100.0% at 8 and 10; uniformly random actions win 5.5%, 4.5%, 5.0%, 5.0%
    (HardMoveFactored: 4.0%, 5.5%, 5.0%, 5.0%).

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(
        self, n_actuators: int = N_ACTUATORS, max_steps: int = MAX_STEPS, render_mode: str | None = None
    ) -> None:
        if not 1 <= n_actuators <= 16:
            raise ValueError(f"HardMove-v0: n_actuators must be in 1..16, got {n_actuators}")
        if max_steps <= 0:
            raise ValueError(f"HardMove-v0: max_steps must be positive, got {max_steps}")
        self._setup_rendering(render_mode, "hierac_envs/HardMove-v0", FIELD_X, FIELD_Y, RENDER_PX_PER_UNIT)
        self.n_actuators = n_actuators
        self._motions = motions(n_actuators).tolist()
        force = spaces.Box(low=np.array([-1.0], np.float32), high=np.array([1.0], np.float32), dtype=np.float32)
        self.action_space = spaces.OneOf(tuple(force for _ in range(2**n_actuators)))
        max_speed = FORCE_SCALE * DT / DAMPING  # the fixed point of v = 0.75 v + 0.1 * 2
        reach = 2 * FIELD_HALF + max_speed * DT * max_steps
        high = np.array([max_speed, max_speed, reach, reach], np.float32)
        self.observation_space = spaces.Box(low=-high, high=high, dtype=np.float32)
        self._x = self._y = self._vx = self._vy = 0.0
        self._target_x = self._target_y = 0.0
        self._last_push = (0.0, 0.0)

    @property
    def agent_xy(self) -> tuple[float, float]:
        """The agent's position in world coordinates."""
        return self._x, self._y

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._x, self._y = (float(v) for v in self.np_random.uniform(-FIELD_HALF, FIELD_HALF, 2))
        self._vx = self._vy = 0.0
        self._target_x, self._target_y = (float(v) for v in self.np_random.uniform(-FIELD_HALF, FIELD_HALF, 2))
        self._last_push = (0.0, 0.0)
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(False)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        fx, fy = self._push(action)
        self._last_push = (fx, fy)
        # World.integrate_state: damp, then the force acts for one dt, then the position moves
        self._vx = self._vx * (1 - DAMPING) + (fx / MASS) * DT
        self._vy = self._vy * (1 - DAMPING) + (fy / MASS) * DT
        self._x += self._vx * DT
        self._y += self._vy * DT
        dx, dy = self._x - self._target_x, self._y - self._target_y
        dist2 = dx * dx + dy * dy
        success = dist2 <= TARGET_DISTANCE**2
        reward = -(dist2 - TARGET_BONUS) if success else -dist2
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, success, False, self._info(success)

    def _push(self, action: tuple[int, np.ndarray]) -> tuple[float, float]:
        """The force of a flat action: HyAR's ``motion[option] * force * 2``."""
        index = int(action[0])
        if not 0 <= index < len(self._motions):
            raise ValueError(
                f"HardMove-v0 (n_actuators={self.n_actuators}): option index must be in "
                f"0..{len(self._motions) - 1}, got {action[0]!r}"
            )
        force = min(max(float(action[1][0]), -1.0), 1.0)
        mx, my = self._motions[index]
        return mx * force * FORCE_SCALE, my * force * FORCE_SCALE

    def _observation(self) -> np.ndarray:
        return np.array([self._vx, self._vy, self._target_x - self._x, self._target_y - self._y], np.float32)

    def _info(self, success: bool) -> dict[str, Any]:
        return {"success": success, "distance": math.hypot(self._x - self._target_x, self._y - self._target_y)}

    def _draw(self) -> np.ndarray:
        canvas = self._field((FIELD_X[0], FIELD_Y[0]), (FIELD_X[1], FIELD_Y[1]))
        canvas.rect((-FIELD_HALF, -FIELD_HALF), (FIELD_HALF, FIELD_HALF), BORDER_RGB)  # the start area
        inside = math.hypot(self._x - self._target_x, self._y - self._target_y) <= TARGET_DISTANCE
        canvas.circle((self._target_x, self._target_y), TARGET_DISTANCE, HIT_RGB if inside else TARGET_RGB, False, 2)
        fx, fy = self._last_push
        if fx or fy:
            canvas.arrow(self.agent_xy, (0.1 * fx, 0.1 * fy), ACTION_RGB, width_px=2)
        canvas.circle(self.agent_xy, AGENT_DRAW_RADIUS, AGENT_RGB)
        canvas.text((16, 8), f"N={self.n_actuators}  PUSH ({fx:+.2f}, {fy:+.2f})", TEXT_RGB, scale=2)
        canvas.text((16, 28), f"V ({self._vx:+.2f}, {self._vy:+.2f})", TEXT_RGB, scale=2)
        return canvas.to_array()


class HardMoveFactoredEnv(HardMoveEnv):
    """Hard Move with a factored action: every actuator at once is idle or pushes with its own force.

    ## Description

    :class:`HardMoveEnv`'s world, rewards, observation and episode ends, with the action of the product node
    of ``action_trees/hard_move_factored*.yaml`` instead of HyAR's 2^n options: n choices of two, a force
    each. Pushing actuators i with forces f_i gives the force ``2·sum_i f_i·d_i / M``, d_i actuator i's
    (rounded) direction and M the norm of the largest on/off combination (as in :func:`motions`), so that
    equal forces give exactly HyAR's flat push and unequal ones reach what the flat action cannot.

    ## Action Space

    ``Tuple`` of n ``OneOf((Box(0,), Box([-1], [1])))``: per actuator ``(0, [])`` (idle) or ``(1, [force])``
    (push, force clipped into [-1, 1]).

    ## Arguments

    ``gymnasium.make("hierac_envs/HardMoveFactored-v0", n_actuators=4, max_steps=30, render_mode=None)``;
    ``HardMoveFactored6-v0``, ``8`` and ``10`` set n.

    ## Version History

    * v0: initial version.
    """

    def __init__(
        self, n_actuators: int = N_ACTUATORS, max_steps: int = MAX_STEPS, render_mode: str | None = None
    ) -> None:
        super().__init__(n_actuators, max_steps, render_mode)
        table = motions(n_actuators)
        # row i of the flat table with only actuator i on (bit n - 1 - i): its direction over M
        self._directions = [table[1 << (n_actuators - 1 - i)].tolist() for i in range(n_actuators)]
        force = spaces.Box(low=np.array([-1.0], np.float32), high=np.array([1.0], np.float32), dtype=np.float32)
        idle = spaces.Box(low=0.0, high=0.0, shape=(0,), dtype=np.float32)
        self.action_space = spaces.Tuple(tuple(spaces.OneOf((idle, force)) for _ in range(n_actuators)))

    def _push(self, action: Any) -> tuple[float, float]:
        if len(action) != self.n_actuators:
            raise ValueError(
                f"HardMoveFactored-v0 (n_actuators={self.n_actuators}): the action needs one (choice, force) per "
                f"actuator, got {len(action)}"
            )
        fx = fy = 0.0
        for i, ((choice, params), (dx, dy)) in enumerate(zip(action, self._directions, strict=True)):
            choice = int(choice)  # python numbers from here: numpy scalars compare far slower
            if choice == 1:
                force = float(params[0])
                force = -1.0 if force < -1.0 else (1.0 if force > 1.0 else force)
                fx += dx * force
                fy += dy * force
            elif choice != 0:
                raise ValueError(
                    f"HardMoveFactored-v0: actuator {i}: choice must be 0 (idle) or 1 (push), got {choice!r}"
                )
        return fx * FORCE_SCALE, fy * FORCE_SCALE


def heuristic(env: gym.Env, obs: np.ndarray) -> tuple[int, np.ndarray]:
    """Scripted policy from the observation: the combination that pushes most nearly towards the target.

    Args:
        env: The env (its unwrapped :class:`HardMoveEnv` gives the motions).
        obs: An observation of :class:`HardMoveEnv`.

    Returns:
        An action in the env's format, with full force.
    """
    table = np.asarray(cast(HardMoveEnv, env.unwrapped)._motions)
    to_target = obs[2:4].astype(np.float64)
    return int(np.argmax(table @ to_target)), np.ones(1, np.float32)
