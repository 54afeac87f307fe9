"""Probe a change of H-PPO settings on one task of the table, the suite or the literature: train one cell,
print its curve and success.

    python benchmarks/probe.py moving --seed 2 --set '{"n_envs": 16}'
    python benchmarks/probe.py chase_attack --set '{"anneal_ent": true}' --steps 500000
    python benchmarks/probe.py moving --seed 5 --takeoff 0.5 900000   # does it take off, and when?
    python benchmarks/probe.py goal --set '{"hidden_sizes": [64, 64]}'
    python benchmarks/probe.py aim --seed 1 --set '{"norm_reward": true}'   # a synthetic task of the suite
    python benchmarks/probe.py moving --env-kwargs '{"max_steps": 201, "max_episode_steps": 201}'   # env kwargs

Trains like ``hierac.table``'s H-PPO cell (the task's tree and budget from ``hierac.table.TASKS``,
``hierac.suite.SUITE`` or ``benchmarks/literature.py``'s tasks, ``HPPOConfig()`` with the ``--set`` fields on
top), then prints the training success rate, each discrete node's normalised entropy (``norm_entropy/<node>``,
1 for uniform) and every other node's entropy (``entropy/<node>``) at 9 evenly spaced points, each node's
approximate KL divergence per update (``approx_kl/<node>``: from the rollout's policy to the one being
updated, on the steps where the node acted, averaged over the update's minibatches) as its median, 90th
percentile and maximum over every update, with where the maximum came, and the greedy and stochastic success
over ``--episodes`` episodes (seeded 10,000 + seed and 20,000 + seed, as the table's cells are). ``--takeoff
RATE STEPS`` instead stops training, on the same schedule, once the training success over the last 100
episodes reaches RATE or past STEPS env steps, and prints where it stopped and the curve up to there, with no
evaluation. ``--env-kwargs`` makes the task's env with those keyword arguments, for training and evaluation
(``hierac.vector.make_env``), e.g. another time limit for Moving.
The probes in ``results/tuning.md`` were run this way, each against the task's settings of its time.
"""

import argparse
import json
import time

import numpy as np
from literature import TASKS as LITERATURE

from hierac.api import train
from hierac.suite import SUITE
from hierac.table import TASKS as TABLE
from hierac.vector import make_env

TASKS = {**SUITE, **TABLE, **LITERATURE}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("task", choices=list(TASKS))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, help="env steps (default: the task's budget)")
    parser.add_argument("--set", type=json.loads, default={}, help="HPPOConfig fields over the defaults, as JSON")
    parser.add_argument("--env-kwargs", type=json.loads, default={},
                        help="keyword arguments of the task's env (training and evaluation), as JSON")  # fmt: skip
    parser.add_argument("--episodes", type=int, default=300, help="evaluation episodes (default 300)")
    parser.add_argument("--save", help="save the trained agent to this file (load it with hierac.load_agent)")
    parser.add_argument("--takeoff", nargs=2, type=float, metavar=("RATE", "STEPS"),
                        help="stop at this training success or past this many env steps; no evaluation")  # fmt: skip
    args = parser.parse_args()
    task = TASKS[args.task]

    def takeoff(metrics: dict[str, float]) -> bool:
        rate, steps = args.takeoff
        return not (metrics["success_rate"] >= rate or metrics["steps"] >= steps)

    start = time.perf_counter()
    config = {**task.hppo, **args.set}
    tree = task.load_tree()
    env = (lambda: make_env(task.env, **args.env_kwargs)) if args.env_kwargs else task.env
    agent = train(tree, env, total_steps=args.steps or task.steps, seed=args.seed, config=config,
                  verbose=0, on_update=takeoff if args.takeoff else None)  # fmt: skip
    seconds = time.perf_counter() - start
    points = [agent.history[int(i * (len(agent.history) - 1) / 8)] for i in range(9)]
    curve = "training success " + " ".join(f"{p['success_rate']:.2f}" for p in points)
    if args.takeoff:
        last = agent.history[-1]
        print(f"{args.task} seed {args.seed} {args.set}: {seconds:.0f} s, stopped at {last['steps']:,} steps with "
              f"training success {last['success_rate']:.2f}; {curve}")  # fmt: skip
    else:
        if args.save:
            agent.save(args.save)
        greedy = agent.evaluate(env, episodes=args.episodes, seed=10_000 + args.seed)["success_rate"]
        sampled = agent.evaluate(env, episodes=args.episodes, seed=20_000 + args.seed, deterministic=False)
        print(f"{args.task} seed {args.seed} {args.set}: {seconds:.0f} s, greedy {greedy:.3f}, stochastic "
              f"{sampled['success_rate']:.3f}; {curve}")  # fmt: skip
    print("  at env steps: " + " ".join(f"{p['steps']:,}" for p in points))
    for info in tree.head_nodes:  # a discrete node's entropy normalised (1: uniform), a Gaussian's in nats
        key = f"{'norm_entropy' if info.kind == 'discrete' else 'entropy'}/{info.name}"
        print(f"  {key}: " + " ".join(f"{p[key]:.2f}" for p in points))
    for info in tree.head_nodes:
        kl = np.array([m[f"approx_kl/{info.name}"] for m in agent.history])
        worst = int(np.nanargmax(kl)) if np.isfinite(kl).any() else 0
        print(f"  approx_kl/{info.name}: median {np.nanmedian(kl):.4f}, 90th percentile {np.nanquantile(kl, 0.9):.4f}, "
              f"max {kl[worst]:.4f} (at {agent.history[worst]['steps']:,} steps) over {len(kl)} updates")  # fmt: skip


if __name__ == "__main__":
    main()
