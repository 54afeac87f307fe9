"""The main job: train H-PPO on the bundled Moving task for a few minutes, then report its greedy success.

    python examples/quickstart.py

Trains for up to 1.5M env steps and stops early once 90% of the last 100 training episodes succeed. Measured
here with seed 0 (2-core machine shared with other jobs): stopped at 873k steps after 243 s, and the greedy
policy then won 76.0% of 200 episodes (the paper's H-PPO: 90.45%; train longer for more).

Moving (Fan et al. 2019; gym-hybrid's dynamics): ACCELERATE(power), TURN(direction) or BRAKE, to stop inside
a target area. The run folder ``runs/quickstart`` gets the tree, config, metrics.csv, checkpoints and the agent.
"""

import argparse
import shutil
from pathlib import Path

import hierac
import hierac_envs  # noqa: F401  (registers hierac_envs/Moving-v0)

ROOT = Path(__file__).resolve().parent.parent
CONFIG = {"learning_rate": 1e-3, "ent_coef": 0.01}  # the rest: HPPOConfig defaults (8 envs, 128 steps, ...)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=1_500_000, help="most env steps to train (default 1.5M)")
    parser.add_argument("--seed", type=int, default=0, help="seed of torch and the envs (default 0)")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "quickstart", help="run folder (replaced)")
    args = parser.parse_args()

    shutil.rmtree(args.out, ignore_errors=True)
    agent = hierac.train(ROOT / "action_trees" / "moving.yaml", "hierac_envs/Moving-v0", total_steps=args.steps,
                         seed=args.seed, config=CONFIG, run_dir=args.out, stop_at_success=0.9)  # fmt: skip
    last = agent.history[-1]
    print(f"trained {last['steps']:,} env steps in {last['time']:.0f} s ({last['sps']:,.0f} steps/s)")
    stats = agent.evaluate("hierac_envs/Moving-v0", episodes=200, seed=12_345)
    print(f"greedy success rate over {stats['episodes']} episodes: {stats['success_rate']:.1%} "
          f"(mean return {stats['mean_return']:.3f}); paper's H-PPO: 90.45%")  # fmt: skip
    print(f"run folder: {args.out}  (hierac eval {args.out} | hierac render {args.out} --out moving.gif)")


if __name__ == "__main__":
    main()
