"""Raw single-process steps per second of every bundled env, through ``gymnasium.make``.

Each env is built with ``gymnasium.make`` (so the registered TimeLimit, OrderEnforcing and
PassiveEnvChecker wrappers are timed too) and stepped with random valid actions sampled before the clock
starts; the resets at episode ends are inside the timed loop. Two rates are printed: per second of wall time,
and per second of this process's CPU time, which other processes on a shared machine disturb far less; for
the envs that simulate an action in frames (``info["frames"]``: Platform, Goal, Hard Goal), the mean frames per
step. An id whose module fails to import is skipped with the reason.

Run from the repository root::

    python benchmarks/env_speed.py --steps 200000
"""

from __future__ import annotations

import argparse
import platform
import sys
import time

import gymnasium as gym

import hierac_envs  # noqa: F401  (registers the ids)
from hierac.cells import command_line

ENV_IDS = (
    "hierac_envs/CatchingPoint-v0",
    "hierac_envs/Moving-v0",
    "hierac_envs/Sliding-v0",
    "hierac_envs/ChaseAttack-v0",
    "hierac_envs/HalfFieldFootball-v0",
    "hierac_envs/Football3Level-v0",
    "hierac_envs/Platform-v0",
    "hierac_envs/Goal-v0",
    "hierac_envs/HardGoal-v0",
    "hierac_envs/HardMove-v0",
    "hierac_envs/HardMove10-v0",
    "hierac_envs/HardMoveFactored10-v0",
)
N_PRESAMPLED = 4096  # distinct actions, cycled through


def steps_per_second(env_id: str, steps: int, seed: int) -> tuple[float, float, int, float | None]:
    """Times ``steps`` env steps (resets included).

    Returns:
        Steps per wall second, per CPU second, episodes finished, and mean ``info["frames"]`` (None without it).
    """
    env = gym.make(env_id)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(N_PRESAMPLED)]
    env.reset(seed=seed)
    episodes = frames = 0
    step = env.step
    start, start_cpu = time.perf_counter(), time.process_time()
    for i in range(steps):
        _, _, terminated, truncated, info = step(actions[i % N_PRESAMPLED])
        frames += info.get("frames", 0)
        if terminated or truncated:
            env.reset()
            episodes += 1
    elapsed, elapsed_cpu = time.perf_counter() - start, time.process_time() - start_cpu
    env.close()
    return steps / elapsed, steps / elapsed_cpu, episodes, (frames / steps if frames else None)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000, help="timed steps per env")
    parser.add_argument("--seed", type=int, default=0, help="seed of the env and of the action sampling")
    parser.add_argument("--ids", nargs="*", default=list(ENV_IDS), help="env ids to time")
    args = parser.parse_args()

    print(f"python {platform.python_version()}, gymnasium {gym.__version__}, {platform.machine()}")
    print(f"{'env id':<36} {'steps/s':>10} {'cpu steps/s':>12} {'episodes':>9} {'frames/step':>12}")
    for env_id in args.ids:
        try:
            rate, cpu_rate, episodes, frames = steps_per_second(env_id, args.steps, args.seed)
        except (ImportError, gym.error.Error) as error:  # a task still being written, or not installed
            print(f"{env_id:<36} {'skipped':>10}  ({type(error).__name__}: {error})")
            continue
        per_step = "–" if frames is None else f"{frames:.1f}"
        print(f"{env_id:<36} {rate:>10,.0f} {cpu_rate:>12,.0f} {episodes:>9} {per_step:>12}")
    print(f"command: {command_line(f'python {sys.argv[0]}')}")


if __name__ == "__main__":
    main()
