"""One-step tasks whose actions are products: n actuators each on or off with a force (factored against flat), a
car that steers, throttles and shifts gear at once (a Dict space), and a MultiDiscrete task."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import hierac

FORCE_TOLERANCE = 0.2  # a force is right within this distance of its target (forces are in [-1, 1])


def actuator_tree(n: int, flat: bool, forces: bool = True) -> dict:
    """Factored: a product of n ``{off: null, on: {force}}`` choices (``{off, on}`` leaves without forces). Flat:
    one choice among the 2^n on/off patterns, each with the forces of its actuators that are on."""
    on_node = {"kind": "continuous", "params": {"force": [-1.0, 1.0]}} if forces else None
    if not flat:
        children = {
            f"a{i}": {"kind": "discrete", "options": {"off": None, "on": on_node and {**on_node, "name": f"force{i}"}}}
            for i in range(n)
        }
        return {"name": f"actuators{n}_factored", "root": {"kind": "product", "children": children}}
    options = {}
    for pattern in range(2**n):
        on = [i for i in range(n) if pattern >> i & 1]
        name = "p" + "".join(str(pattern >> i & 1) for i in range(n))
        params = {f"f{i}": [-1.0, 1.0] for i in on}
        options[name] = {"kind": "continuous", "params": params} if on and forces else None
    return {"name": f"actuators{n}_flat", "root": {"kind": "discrete", "options": options}}


class Actuators(gym.Env):
    """n actuators: the observation holds the target on/off pattern and the target force of each; the reward is
    the share of actuators set right (on/off matches; an actuator that is on also needs its force within
    :data:`FORCE_TOLERANCE`). Success: all right. One step per episode.

    The action space is the canonical space of :func:`actuator_tree` (``flat`` picks which); without ``forces``
    an actuator is only on or off.
    """

    def __init__(self, n: int = 6, flat: bool = False, forces: bool = True):
        self.n, self.flat, self.forces = n, flat, forces
        self.action_space = hierac.load_tree(actuator_tree(n, flat, forces)).to_space()
        self.observation_space = spaces.Box(-1.0, 1.0, (2 * n,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._on = self.np_random.integers(2, size=self.n).astype(bool)
        self._force = self.np_random.uniform(-1.0, 1.0, self.n).astype(np.float32)
        return np.concatenate([self._on.astype(np.float32), self._force]), {}

    def _decode(self, action) -> tuple[np.ndarray, np.ndarray]:
        on, force = np.zeros(self.n, dtype=bool), self._force.copy()  # without forces, every force is right
        if self.flat:
            pattern, forces = action if self.forces else (action, None)
            on[:] = [pattern >> i & 1 for i in range(self.n)]
            if self.forces:
                force[on] = forces
        else:
            for i, part in enumerate(action):
                choice, sub = part if self.forces else (part, None)
                on[i] = choice == 1
                if self.forces and on[i]:
                    force[i] = sub[0]
        return on, force

    def step(self, action):
        on, force = self._decode(action)
        right = (on == self._on) & (~on | (np.abs(force - self._force) <= FORCE_TOLERANCE))
        obs = np.concatenate([self._on.astype(np.float32), self._force])
        return obs, float(right.mean()), True, False, {"success": bool(right.all())}


class Car(gym.Env):
    """Steer (Box in [-1, 1]), throttle (Box in [0, 1]) and gear (Discrete(3)) at once, a ``Dict`` action space.

    The observation is the target steer, the target throttle and a one-hot of the target gear; reward: the
    share of parts right (steer and throttle within 0.1 of their range, the gear equal). One step per episode.
    """

    action_space = spaces.Dict({
        "steer": spaces.Box(-1.0, 1.0, (1,), np.float32),
        "throttle": spaces.Box(0.0, 1.0, (1,), np.float32),
        "gear": spaces.Discrete(3),
    })  # fmt: skip
    observation_space = spaces.Box(-1.0, 1.0, (5,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._target = (float(self.np_random.uniform(-1, 1)), float(self.np_random.uniform(0, 1)),
                        int(self.np_random.integers(3)))  # fmt: skip
        return self._obs(), {}

    def _obs(self) -> np.ndarray:
        steer, throttle, gear = self._target
        return np.array([steer, throttle, *np.eye(3)[gear]], np.float32)

    def step(self, action):
        steer, throttle, gear = self._target
        right = [abs(float(action["steer"][0]) - steer) <= 0.2, abs(float(action["throttle"][0]) - throttle) <= 0.1,
                 int(action["gear"]) == gear]  # fmt: skip
        return self._obs(), float(np.mean(right)), True, False, {"success": all(right)}


class Digits(gym.Env):
    """A ``MultiDiscrete([3, 3, 3])`` task: the observation shows three target digits (one-hot); reward: the
    share of digits right. One step per episode."""

    action_space = spaces.MultiDiscrete([3, 3, 3])
    observation_space = spaces.Box(0.0, 1.0, (9,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._digits = self.np_random.integers(3, size=3)
        return np.eye(3, dtype=np.float32)[self._digits].ravel(), {}

    def step(self, action):
        right = np.asarray(action) == self._digits
        obs = np.eye(3, dtype=np.float32)[self._digits].ravel()
        return obs, float(right.mean()), True, False, {"success": bool(right.all())}
