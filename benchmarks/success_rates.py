"""Success rates of each bundled env's scripted heuristic and of a uniformly random policy.

    python benchmarks/success_rates.py                 # 200 episodes per env and policy
    python benchmarks/success_rates.py --episodes 2000 --ids hierac_envs/Moving-v0

Each env is built with ``gymnasium.make``; episode ``i`` starts from ``reset(seed=i)``, and the random policy
draws ``action_space.sample()`` from a space seeded once with 0 (masks ignored). An episode is a win when its
last step reports ``info["success"]``. The heuristics live in the env modules.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import hierac_envs  # noqa: F401  (registers the ids)
from hierac_envs.catching_point import heuristic as catching_point
from hierac_envs.chase_attack import heuristic as chase_attack
from hierac_envs.football import heuristic as half_field_football
from hierac_envs.football import heuristic_3level as football_3level
from hierac_envs.goal import heuristic as goal
from hierac_envs.hard_move import heuristic as hard_move
from hierac_envs.moving import heuristic as moving

Policy = Callable[[gym.Env, np.ndarray], object]
# None: no scripted policy (Platform, the factored Hard Move trees), random play only
HEURISTICS: dict[str, Policy | None] = {
    "hierac_envs/CatchingPoint-v0": catching_point,
    "hierac_envs/Moving-v0": moving,
    "hierac_envs/Sliding-v0": moving,
    "hierac_envs/ChaseAttack-v0": chase_attack,
    "hierac_envs/HalfFieldFootball-v0": half_field_football,
    "hierac_envs/Football3Level-v0": football_3level,
    "hierac_envs/Platform-v0": None,
    "hierac_envs/Goal-v0": goal,
    "hierac_envs/HardGoal-v0": goal,
    "hierac_envs/GoalFeatures-v0": goal,
    "hierac_envs/HardGoalFeatures-v0": goal,
    **{f"hierac_envs/HardMove{n}-v0": hard_move for n in ("", 6, 8, 10)},
    **{f"hierac_envs/HardMoveFactored{n}-v0": None for n in ("", 6, 8, 10)},
}


def play(env_id: str, policy: Policy | None, episodes: int) -> tuple[float, list[int], float]:
    """The fraction of ``episodes`` won by ``policy(unwrapped env, obs)`` (random actions when None), the
    length of each episode and the mean episode return."""
    env = gym.make(env_id)
    env.action_space.seed(0)
    wins, lengths, total = 0, [], 0.0
    for seed in range(episodes):
        obs, info = env.reset(seed=seed)
        terminated = truncated = False
        steps = 0
        while not (terminated or truncated):
            action = env.action_space.sample() if policy is None else policy(env.unwrapped, obs)
            obs, reward, terminated, truncated, info = env.step(action)
            total += float(reward)
            steps += 1
        wins += bool(info["success"])
        lengths.append(steps)
    env.close()
    return wins / episodes, lengths, total / episodes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=200, help="episodes per env and policy (default 200)")
    parser.add_argument("--ids", nargs="*", default=list(HEURISTICS), help="env ids (default: every bundled one)")
    args = parser.parse_args()
    print(
        f"| id | heuristic wins | its episode steps, mean / max | random wins | random return |"
        f"  ({args.episodes} episodes each)"
    )
    print("|---|---|---|---|---|")
    for env_id in args.ids:
        scripted = "none | –"
        if HEURISTICS[env_id] is not None:
            heuristic, lengths, _ = play(env_id, HEURISTICS[env_id], args.episodes)
            scripted = f"{heuristic:.1%} | {np.mean(lengths):.1f} / {max(lengths)}"
        random, _, random_return = play(env_id, None, args.episodes)
        print(f"| `{env_id}` | {scripted} | {random:.2%} | {random_return:.3f} |", flush=True)


if __name__ == "__main__":
    main()
