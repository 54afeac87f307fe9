"""Rollout envs as Ray actors: the cost of one remote step, and what it buys for a slow simulator.

    python benchmarks/ray_actor_step.py                     # about a minute, on a new local Ray instance
    python benchmarks/ray_actor_step.py --sim-hz 300 --envs 4 --steps 500

Measures, on Moving-v0 (a fast env, so the step itself is negligible): the time of ``env.step`` in this
process and of a step through a Ray actor (``ray.get(actor.step.remote(action))``), whose difference is Ray's
cost per call. Then, for a simulator of ``--sim-hz`` steps per second (Moving-v0 with a sleep of 1/sim-hz
in each step, standing in for a slow physics engine such as the original Platform's), vector steps per
second of ``--envs`` envs stepped in lockstep three ways, as ``hierac.train`` makes them: one after another in
this process (``vectorization="sync"``, the default), in subprocesses (``"async"``, gymnasium's
AsyncVectorEnv), and as Ray actors (one ``ray.get`` over the envs' remote steps).
"""

from __future__ import annotations

import argparse
import time
from functools import partial

import gymnasium as gym
import ray

import hierac_envs  # noqa: F401  (registers Moving-v0, also in the actors and subprocesses)
from hierac.vector import make_vector_env

ENV = "hierac_envs/Moving-v0"


class SlowSimulator(gym.Wrapper):
    """An env that takes ``1 / hz`` seconds per step, as a slow simulator does (a sleep: no CPU used)."""

    def __init__(self, env: gym.Env, hz: float):
        super().__init__(env)
        self.delay = 1.0 / hz

    def step(self, action):
        time.sleep(self.delay)
        return self.env.step(action)


def make(hz: float | None) -> gym.Env:
    import hierac_envs  # noqa: F401, F811  (in a subprocess or an actor too)

    env = gym.make(ENV)
    return env if hz is None else SlowSimulator(env, hz)


@ray.remote(num_cpus=0)  # a slow simulator mostly waits: every actor fits on a small machine
class EnvActor:
    """One env in a Ray worker process."""

    def __init__(self, hz: float | None, seed: int):
        self.env = make(hz)
        self.env.reset(seed=seed)
        self.env.action_space.seed(seed)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            obs, info = self.env.reset()
        return obs, reward, terminated, truncated

    def sample(self):
        return self.env.action_space.sample()


def per_step_local(steps: int) -> float:
    env = make(None)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return (time.perf_counter() - start) / steps


def per_step_actor(steps: int) -> float:
    actor = EnvActor.remote(None, 0)
    actions = [ray.get(actor.sample.remote()) for _ in range(steps)]
    ray.get(actor.step.remote(actions[0]))  # the actor has started
    start = time.perf_counter()
    for action in actions:
        ray.get(actor.step.remote(action))
    return (time.perf_counter() - start) / steps


def vector_rate(kind: str, hz: float, n: int, steps: int) -> float:
    """Vector steps per second of ``n`` slow envs stepped in lockstep."""
    sample = make(None).action_space
    sample.seed(0)
    actions = [[sample.sample() for _ in range(n)] for _ in range(steps)]
    if kind == "ray":
        actors = [EnvActor.remote(hz, i) for i in range(n)]
        ray.get([a.step.remote(actions[0][i]) for i, a in enumerate(actors)])
        start = time.perf_counter()
        for row in actions:
            ray.get([a.step.remote(row[i]) for i, a in enumerate(actors)])
        return steps / (time.perf_counter() - start)
    envs, _ = make_vector_env(partial(make, hz), n, kind)  # as hierac.train makes its envs
    envs.reset(seed=0)
    envs.step(tuple(actions[0]))
    start = time.perf_counter()
    for row in actions:
        envs.step(tuple(row))
    rate = steps / (time.perf_counter() - start)
    envs.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sim-hz", type=float, default=300.0, help="the slow simulator's steps/s (default 300)")
    parser.add_argument("--envs", type=int, default=4, help="envs stepped in lockstep (default 4)")
    parser.add_argument("--steps", type=int, default=500, help="steps per measurement (default 500)")
    args = parser.parse_args()
    start = time.perf_counter()
    ray.init(include_dashboard=False)
    print(f"ray.init: {time.perf_counter() - start:.1f} s")
    local, remote = per_step_local(args.steps * 4), per_step_actor(args.steps)
    print(f"Moving-v0 step: {local * 1e6:.0f} us in this process, {remote * 1e3:.2f} ms through a Ray actor "
          f"(Ray's cost per call: {(remote - local) * 1e3:.2f} ms)")  # fmt: skip
    print(f"{args.envs} envs of {args.sim_hz:.0f} steps/s each, vector steps/s (env steps/s = x{args.envs}):")
    for kind in ("sync", "async", "ray"):
        print(f"  {kind:5s}: {vector_rate(kind, args.sim_hz, args.envs, args.steps):7.1f}")
    ray.shutdown()


if __name__ == "__main__":
    main()
