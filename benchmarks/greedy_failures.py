"""Where a greedy policy fails: how each failed greedy episode ended, and what the sampled policy would do there.

    python benchmarks/probe.py moving --seed 1 --save /tmp/moving1.pt
    python benchmarks/greedy_failures.py /tmp/moving1.pt hierac_envs/Moving-v0 --episodes 200

Runs ``--episodes`` greedy episodes (reset seeds ``--seed``, ``--seed`` + 1, ...). For each one that does not
reach ``info["success"]`` it prints its length, the root options of its last 10 steps, and the root-option
frequencies of ``--samples`` sampled actions at its final observation. A failure whose last ``--stall``
steps all took one root option is counted as a stall: a state the deterministic policy repeats until the
episode ends, where a sampled policy would take another option with the printed probability. Last, the share
of each root option over every greedy step of every episode.
"""

import argparse

import gymnasium as gym
import numpy as np

import hierac_envs  # noqa: F401  (registers the bundled tasks)
from hierac import load_agent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("agent", help="a file saved by Agent.save (e.g. probe.py --save)")
    parser.add_argument("env", help="gymnasium id of the env")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=5000, help="reset seed of the first episode")
    parser.add_argument("--samples", type=int, default=4000, help="sampled actions per final observation")
    parser.add_argument("--stall", type=int, default=20, help="repeated steps that make a stall")
    args = parser.parse_args()
    agent = load_agent(args.agent)
    names = list(agent.tree.root.options)
    env = gym.make(args.env)
    failures = stalls = 0
    shares = np.zeros(len(names))  # root options over every greedy step
    other = []  # at each stall: the sampled probability of leaving the stalled option
    for episode in range(args.episodes):
        obs, info = env.reset(seed=args.seed + episode)
        options = []
        done = False
        while not done:
            action = agent.act(obs, info)
            options.append(int(action[0]))
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        shares += np.bincount(options, minlength=len(names))
        if info.get("success"):
            continue
        failures += 1
        discrete, _ = agent.act_batch(np.repeat(obs[None], args.samples, 0), None, deterministic=False)
        freq = np.bincount(discrete[:, 0], minlength=len(names)) / args.samples
        last = options[-args.stall :]
        stalled = len(options) >= args.stall and len(set(last)) == 1
        if stalled:
            stalls += 1
            other.append(1.0 - freq[last[0]])
        print(f"episode {episode}: {len(options)} steps, last options {[names[o] for o in options[-10:]]}, "
              f"sampled there: " + ", ".join(f"{n} {p:.2f}" for n, p in zip(names, freq)))  # fmt: skip
    print(f"{failures} of {args.episodes} greedy episodes failed; {stalls} ended in a stall (one option for the "
          f"last {args.stall} steps)" + (f", where sampling leaves it with probability {np.mean(other):.2f} on "
          f"average" if other else ""))  # fmt: skip
    shares /= shares.sum()
    print("root options over every greedy step: " + ", ".join(f"{n} {p:.2f}" for n, p in zip(names, shares)))


if __name__ == "__main__":
    main()
