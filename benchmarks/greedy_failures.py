"""Where a greedy policy fails: how each failed greedy episode ended, and what the sampled policy would do there.

    python benchmarks/probe.py moving --seed 1 --save /tmp/moving1.pt
    python benchmarks/greedy_failures.py /tmp/moving1.pt hierac_envs/Moving-v0 --episodes 200

Runs ``--episodes`` greedy episodes (reset seeds ``--seed``, ``--seed`` + 1, ...) in the env made from its id
and ``--env-kwargs`` (the agent's probe's, where it had some). For each one that does not reach
``info["success"]`` it prints its length, the root options of its last 10 steps, and the root-option
frequencies of ``--samples`` sampled actions at its final observation. A failure whose last ``--stall``
steps all took one root option is counted as a stall: a state the deterministic policy repeats until the
episode ends, where a sampled policy would take another option with the printed probability. Last, the share
of each root option over every greedy step of every episode, and for each parameter of a root option's
continuous child, over the greedy steps that took that option: how often the greedy value and one sampled
value (drawn at the same observation) lie on a bound, and their mean distance as a share of the range. A
sampled value far more often on a bound than the greedy one marks a wide Gaussian cut at the bounds: the
samples pile up at the two ends while the greedy action, the mean, lies between them.

With ``--by-node``, it evaluates instead, over the same episodes, the greedy and the sampled policy and, for
each node with a head, the policy that samples at that node and takes the mode everywhere else: the node
whose sampling wins back the sampled policy's success is the one whose greedy choice fails::

    python benchmarks/greedy_failures.py runs/quickstart/agent.pt hierac_envs/Football3Level-v0 --by-node
    python benchmarks/probe.py deep_tree --seed 1 --save /tmp/deep_tree1.pt
    python benchmarks/greedy_failures.py /tmp/deep_tree1.pt hierac_synthetic/DeepTree-v0 --by-node

With ``--by-start FEATURE``, it also prints the greedy success over bins of one feature of the episodes' first
observations (an index into the flattened observation, ``gymnasium.spaces.flatten``), with each bin's most
frequent first root option: whether the policy has learnt a plan from some start states and not from others::

    python benchmarks/probe.py goal --steps 1000000 --episodes 500 --save /tmp/goal0.pt
    python benchmarks/greedy_failures.py /tmp/goal0.pt hierac_envs/Goal-v0 --by-start 1   # the player's y

With ``--first-action``, every episode's first step takes that action (``[option, [parameters]]`` for a
one-of root, in the env's own units) and the greedy policy plays on from there (the reports count its steps
only; ``--by-start``'s first option is its first): whether a plan's first step is what the policy lacks from
those starts, or what comes after it::

    python benchmarks/greedy_failures.py /tmp/goal0.pt hierac_envs/Goal-v0 --by-start 1 --first-action '[0, [0, 0]]'
"""

import argparse
import json
from collections.abc import Callable

import gymnasium as gym
import numpy as np

from hierac import Agent, load_agent
from hierac.observations import batch_of_one
from hierac.vector import make_env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("agent", help="a file saved by Agent.save (e.g. probe.py --save)")
    parser.add_argument("env", help="gymnasium id of the env")
    parser.add_argument("--env-kwargs", type=json.loads, default={}, help="keyword arguments of the env, as JSON")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=5000, help="reset seed of the first episode")
    parser.add_argument("--samples", type=int, default=4000, help="sampled actions per final observation")
    parser.add_argument("--stall", type=int, default=20, help="repeated steps that make a stall")
    parser.add_argument("--by-node", action="store_true", help="success with each node sampled, the rest greedy")
    parser.add_argument("--by-start", type=int, metavar="FEATURE", help="greedy success over bins of this feature "
                        "of the flattened first observation")  # fmt: skip
    parser.add_argument("--bins", type=int, default=10, help="bins of --by-start (default 10)")
    parser.add_argument("--first-action", type=json.loads, metavar="JSON", help="the first step's action, "
                        "[option, [parameters]] (the greedy policy takes every later step)")  # fmt: skip
    args = parser.parse_args()
    agent = load_agent(args.agent)
    if args.by_node:
        by_node(agent, lambda: make_env(args.env, **args.env_kwargs), args.episodes, args.seed)
        return
    names = list(agent.tree.root.options)
    env = make_env(args.env, **args.env_kwargs)
    failures = stalls = 0
    shares = np.zeros(len(names))  # root options over every greedy step
    params = Spread(agent)
    other = []  # at each stall: the sampled probability of leaving the stalled option
    starts = []  # (feature --by-start of the first observation, success, first root option)
    for episode in range(args.episodes):
        obs, info = env.reset(seed=args.seed + episode)
        first = obs
        done = False
        if args.first_action is not None:  # a step the policy did not choose: not in options nor in params
            forced = (int(args.first_action[0]), np.asarray(args.first_action[1], np.float32))
            obs, _, terminated, truncated, info = env.step(forced)
            done = terminated or truncated
        options = []  # the root option of each greedy step
        while not done:
            action = agent.act(obs, info)
            options.append(int(action[0]))
            params.add(obs, info)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        shares += np.bincount(options, minlength=len(names))
        if args.by_start is not None:
            feature = gym.spaces.flatten(env.observation_space, first)[args.by_start]
            starts.append((float(feature), bool(info.get("success")), options[0] if options else forced[0]))
        if info.get("success"):
            continue
        failures += 1
        discrete, _ = agent.act_batch(*batch_of_one((obs, info), args.samples), deterministic=False)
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
    if shares.any():  # none where every episode ended at a --first-action step
        shares /= shares.sum()
        print("root options over every greedy step: " + ", ".join(f"{n} {p:.2f}" for n, p in zip(names, shares)))
    params.report()
    if starts:
        by_start(starts, args.by_start, args.bins, names)


def by_start(starts: list[tuple[float, bool, int]], feature: int, bins: int, names: list[str]) -> None:
    """Greedy success and the most frequent first root option per equal-width bin of the start feature."""
    values = np.array([v for v, _, _ in starts])
    edges = np.linspace(values.min(), values.max(), bins + 1)
    index = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, bins - 1)
    print(f"greedy success by feature {feature} of the first observation:")
    for b in range(bins):
        rows = [start for start, i in zip(starts, index) if i == b]
        if not rows:
            continue
        success = np.mean([s for _, s, _ in rows])
        first = np.bincount([o for _, _, o in rows], minlength=len(names))
        print(f"  [{edges[b]:.3g}, {edges[b + 1]:.3g}]: {len(rows)} episodes, success {success:.2f}, first option "
              f"{names[int(first.argmax())]} ({first.max() / len(rows):.2f})")  # fmt: skip


def by_node(agent: Agent, env: Callable[[], gym.Env], episodes: int, seed: int) -> None:
    nodes = [info.name for info in agent.layout.head_nodes]
    modes = {"greedy": True, "sampled": False} | {f"sampled at {n} only": set(nodes) - {n} for n in nodes}
    for name, deterministic in modes.items():
        stats = agent.evaluate(env, episodes=episodes, deterministic=deterministic, seed=seed)
        print(f"{name:<36} success {stats['success_rate']:.3f}  mean return {stats['mean_return']:.3f}")


class Spread:
    """Greedy against sampled values of the root options' continuous children, at the greedy steps, in the
    policy's normalised space (the bounds are -1 and 1; a value past one acts as the bound)."""

    def __init__(self, agent: Agent):
        self.agent = agent
        self.children = agent.layout.children[0]  # the root is node 0
        self.rows: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}

    def add(self, obs: np.ndarray, info: dict) -> None:
        batch = batch_of_one((obs, info))  # its info: the masks
        greedy_d, greedy_c = self.agent.act_batch(*batch)
        sampled_d, sampled_c = self.agent.act_batch(*batch, deterministic=False)
        child = self.children[int(greedy_d[0, 0])]
        # a sample that took another option has no value for this one
        if child is not None and child in self.agent.layout.slices and sampled_d[0, 0] == greedy_d[0, 0]:
            cut = self.agent.layout.slices[child]
            self.rows.setdefault(child, []).append((greedy_c[0, cut], sampled_c[0, cut]))

    def report(self) -> None:
        for child, rows in self.rows.items():
            greedy, sampled = (np.clip(np.array(side), -1.0, 1.0) for side in zip(*rows))
            for j in range(greedy.shape[1]):
                at_bound = [np.mean(np.abs(v[:, j]) >= 1.0) for v in (greedy, sampled)]
                spread = np.mean(np.abs(sampled[:, j] - greedy[:, j])) / 2.0
                print(f"{self.agent.layout.nodes[child].name}[{j}] over {len(rows)} greedy steps: on a bound greedy "
                      f"{at_bound[0]:.2f}, sampled {at_bound[1]:.2f}; mean |sampled - greedy| {spread:.3f} of the "
                      f"range")  # fmt: skip


if __name__ == "__main__":
    main()
