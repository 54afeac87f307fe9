"""The main job: train H-PPO on the three-level Football task for about 10 minutes, then report its greedy success.

    python examples/quickstart.py [--steps N --seed S --out DIR --set JSON]

Football3Level-v0: one player on half a pitch with no goalie must get to the ball and score, by moving
(dash(power, direction) or turn(direction)) or playing the ball (kick(power, direction) or shoot at the left,
centre or right of the goal mouth); the env masks the ball branch while the ball is not kickable. The tree is
action_trees/football_3level.yaml as shipped and the config ``HPPOConfig()``: nothing here is tuned for the
task. Training runs 1M env steps; the greedy policy (the most likely option at every level, the mode of every
parameter's distribution) then plays 500 episodes.

Measured with the README's first command from a fresh clone of 800d8e7 (seed 0, a 2-core machine): 1M env
steps in 207 s, then 99.6% greedy success over 500 episodes; the policy sampled as it trained wins 98.0%. A
fresh clone of 05816d4, the same defaults, won 99.4% and 98.8% (115 s, one training run beside it). With the
Gaussian std's floor at 0.01 (the defaults before), a fresh clone of 6aa2485 won 98.0% and 99.2% (108 s,
unloaded); with the least-option floor on a linear scale, a fresh clone of 72d516b
won 99.2% and 98.8%. With the entropy floor (the defaults before those), a fresh clone of c65b3e0 won 99.4% and
100.0% (224 s, an otherwise idle machine). With (64, 64) hidden layers, the default up to commit 664c8ec, a
fresh clone of 5e2771b won 99.8% and 99.2%; on the tree with Gaussian directions, as the tree was up to commit
4cf8f72, the same seed won 96.6% greedy, and 55.8% without the cap on the Gaussian std as well
(`results/tuning.md`, "The greedy gap of the main job"). Runs on other machines, or with other BLAS threads,
differ in the last bits of their floats, and so in their figures.

The run folder ``runs/quickstart`` gets the tree, config, metrics.csv, checkpoints and the agent.
"""

import argparse
import json
import shutil
from pathlib import Path

import hierac
import hierac_envs  # noqa: F401  (registers hierac_envs/Football3Level-v0)

ROOT = Path(__file__).resolve().parent.parent
ENV = "hierac_envs/Football3Level-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=1_000_000, help="env steps to train (default 1M)")
    parser.add_argument("--seed", type=int, default=0, help="seed of torch, numpy and the envs (default 0)")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "quickstart", help="run folder (replaced)")
    parser.add_argument("--set", type=json.loads, default={}, help="HPPOConfig fields over the defaults, as JSON")
    args = parser.parse_args()

    tree = hierac.load_tree(ROOT / "action_trees" / "football_3level.yaml")
    shutil.rmtree(args.out, ignore_errors=True)
    agent = hierac.train(tree, ENV, total_steps=args.steps, seed=args.seed, run_dir=args.out, config=args.set)
    last = agent.history[-1]
    print(f"trained {last['steps']:,} env steps in {last['time']:.0f} s ({last['sps']:,.0f} steps/s); training "
          f"success over the last 100 episodes {last['success_rate']:.0%}")  # fmt: skip
    stats = agent.evaluate(ENV, episodes=500, seed=12_345)
    print(f"greedy success rate over {stats['episodes']} episodes: {stats['success_rate']:.1%} "
          f"(mean return {stats['mean_return']:.2f})")  # fmt: skip
    sampled = agent.evaluate(ENV, episodes=500, seed=12_345, deterministic=False)
    print(f"sampled, as it trained: {sampled['success_rate']:.1%} (mean return {sampled['mean_return']:.2f})")
    print(f"run folder: {args.out}  (hierac eval {args.out} | hierac render {args.out} --out football.gif)")


if __name__ == "__main__":
    main()
