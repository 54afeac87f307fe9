"""End-to-end training throughput of ``hierac`` against Stable-Baselines3's PPO on ``CartPole-v1``.

Env steps per second of the whole training loop (rollouts + updates), with equal settings on both sides:
n_steps 128 per env, 4 epochs of 4 minibatches, actor and critic each a separate (64, 64) tanh MLP, gamma
0.99, GAE lambda 0.95, clip 0.2, Adam lr 3e-4 (constant), ent_coef 0, vf_coef 0.5, grad-norm clip 0.5, no
observation normalisation (SB3's PPO has none without VecNormalize; ``--norm-obs both`` adds hierac with
its default ``norm_obs=True`` as an extra, labelled row). Both run in this one process with the same
``torch.set_num_threads``; SB3 with ``make_vec_env`` (a ``DummyVecEnv``) on ``device="cpu"``, hierac with
its default sync vector env.

What is timed: construction (env, network, optimiser, first reset) is outside the clock on both sides;
the clock covers ``Trainer.run`` for hierac and ``PPO.learn`` for SB3. Both libraries run once briefly
before any timing, so that one-time lazy imports (Adam's first step imports ``torch._dynamo``) land in
neither measurement. Every measurement is repeated; repetitions alternate which library goes first, and
the table shows the median of the wall time and of this process's CPU time (on a shared machine other jobs
stretch the wall clock, the CPU time much less; read ``steps/cpu-s`` there).

``--profile`` instead runs cProfile over hierac's training loop alone and prints the top functions by
own time, and a split of the loop into rollout and update measured without the profiler.

SB3 is a benchmark-only dependency (the ``bench`` extra: ``pip install -e '.[bench]'``). Run from the
repository root::

    python benchmarks/throughput.py                # about 3.5 CPU-minutes; more wall time on a busy machine
    python benchmarks/throughput.py --threads 2 --n-envs 8 --steps 10240   # 2 threads: much slower here
    python benchmarks/throughput.py --profile
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import os
import platform
import pstats
import statistics
import sys
import time
from collections.abc import Callable
from typing import NamedTuple

import gymnasium as gym
import numpy as np
import torch
from torch import nn

import hierac
import hierac.hppo
from hierac.cells import command_line

ENV_ID = "CartPole-v1"
N_STEPS = 128  # per env per rollout
N_EPOCHS = 4
N_MINIBATCHES = 4
HIDDEN = (64, 64)
GAMMA, GAE_LAMBDA, CLIP, LR = 0.99, 0.95, 0.2, 3e-4
ENT_COEF, VF_COEF, MAX_GRAD_NORM = 0.0, 0.5, 0.5
WARMUP_ROLLOUTS = 2


class Result(NamedTuple):
    """One timed training run."""

    steps: int
    seconds: float  # wall clock
    cpu_seconds: float  # this process's CPU time: less sensitive to other jobs on a shared machine
    return_mean: float  # mean return of the last 100 training episodes: both sides should learn alike


def hierac_config(n_envs: int, norm_obs: bool, threads: int) -> dict:
    """hierac's config at the shared settings, with no entropy term at any point of training (no floor, no late
    penalty; its other defaults already match the rest: Adam eps 1e-5, per-minibatch advantage normalisation,
    no value clipping, separate critic trunk)."""
    return dict(
        n_envs=n_envs, n_steps=N_STEPS, n_epochs=N_EPOCHS, n_minibatches=N_MINIBATCHES, hidden_sizes=HIDDEN,
        activation="tanh", gamma=GAMMA, gae_lambda=GAE_LAMBDA, clip_coef=CLIP, learning_rate=LR, anneal_lr=False,
        ent_coef=ENT_COEF, late_ent_coef=ENT_COEF, target_entropy=None, vf_coef=VF_COEF, max_grad_norm=MAX_GRAD_NORM,
        norm_obs=norm_obs, torch_threads=threads,
    )  # fmt: skip


def run_hierac(n_envs: int, steps: int, seed: int, norm_obs: bool, threads: int) -> Result:
    trainer = hierac.Trainer(None, ENV_ID, seed=seed, config=hierac_config(n_envs, norm_obs, threads))
    try:
        start, cpu_start = time.perf_counter(), time.process_time()
        trainer.run(steps, verbose=0)
        seconds, cpu_seconds = time.perf_counter() - start, time.process_time() - cpu_start
        return Result(trainer.loop.steps, seconds, cpu_seconds, trainer.loop.stats.summary()["return_mean"])
    finally:
        trainer.close()


def run_sb3(n_envs: int, steps: int, seed: int, threads: int) -> Result:
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    envs = make_vec_env(ENV_ID, n_envs=n_envs, seed=seed)  # DummyVecEnv of Monitor-wrapped envs
    model = PPO(
        "MlpPolicy", envs, n_steps=N_STEPS, batch_size=n_envs * N_STEPS // N_MINIBATCHES, n_epochs=N_EPOCHS,
        learning_rate=LR, gamma=GAMMA, gae_lambda=GAE_LAMBDA, clip_range=CLIP, ent_coef=ENT_COEF, vf_coef=VF_COEF,
        max_grad_norm=MAX_GRAD_NORM, policy_kwargs=dict(net_arch=dict(pi=list(HIDDEN), vf=list(HIDDEN)),
        activation_fn=nn.Tanh), device="cpu", seed=seed, verbose=0,
    )  # fmt: skip
    torch.set_num_threads(threads)  # SB3 sets no thread count of its own; the same value hierac sets in run()
    try:
        start, cpu_start = time.perf_counter(), time.process_time()
        model.learn(total_timesteps=steps)
        seconds, cpu_seconds = time.perf_counter() - start, time.process_time() - cpu_start
        returns = [info["r"] for info in model.ep_info_buffer]  # last 100 episodes, from its Monitor
        return Result(model.num_timesteps, seconds, cpu_seconds, float(np.mean(returns)) if returns else math.nan)
    finally:
        envs.close()


def contenders(args: argparse.Namespace) -> dict[str, Callable[[int, int, int], Result]]:
    """Label -> run(n_envs, steps, seed), in the order of the table."""
    runs: dict[str, Callable[[int, int, int], Result]] = {}
    if args.norm_obs in ("off", "both"):
        runs["hierac norm_obs=False"] = lambda n, s, seed: run_hierac(n, s, seed, False, args.threads)
    if args.norm_obs in ("on", "both"):
        runs["hierac norm_obs=True"] = lambda n, s, seed: run_hierac(n, s, seed, True, args.threads)
    runs["sb3 PPO"] = lambda n, s, seed: run_sb3(n, s, seed, args.threads)
    return runs


def warm_up(args: argparse.Namespace) -> None:
    """A couple of rollouts of each side, untimed: lazy imports and first-call set-up land in neither."""
    for run in contenders(args).values():
        run(8, WARMUP_ROLLOUTS * 8 * N_STEPS, args.seed)


def measure(args: argparse.Namespace, n_envs: int, steps: int) -> dict[str, list[Result]]:
    """``args.repeats`` runs of every contender; repetition r starts at a different contender in turn."""
    runs = contenders(args)
    labels = list(runs)
    results: dict[str, list[Result]] = {label: [] for label in labels}
    for rep in range(args.repeats):
        shift = rep % len(labels)
        for label in labels[shift:] + labels[:shift]:
            result = runs[label](n_envs, steps, args.seed + rep)
            results[label].append(result)
            print(
                f"  {label}, n_envs {n_envs}, run {rep + 1}: {result.steps / result.seconds:,.0f} steps/s, "
                f"{result.steps / result.cpu_seconds:,.0f} steps/cpu-s",
                file=sys.stderr, flush=True,
            )  # fmt: skip
    return results


def median_rates(results: list[Result]) -> tuple[float, float]:
    """(steps per wall second, steps per CPU second), each from the median time over the runs."""
    steps = results[0].steps
    return steps / statistics.median(r.seconds for r in results), steps / statistics.median(
        r.cpu_seconds for r in results
    )


def print_table(rows: list[tuple[str, int, list[Result]]], repeats: int) -> None:
    header = f"{'library':<22} {'n_envs':>6} {'steps':>8} {'wall s':>7} {'steps/s':>8} {'cpu s':>7} {'steps/cpu-s':>11}"
    print(f"\n{header} {'return':>6}  steps/s of each run")
    for label, n_envs, results in rows:
        sps, cpu_sps = median_rates(results)
        wall, cpu = statistics.median(r.seconds for r in results), statistics.median(r.cpu_seconds for r in results)
        each = ", ".join(f"{r.steps / r.seconds:,.0f}" for r in results)
        returns = statistics.median(r.return_mean for r in results)
        print(
            f"{label:<22} {n_envs:>6} {results[0].steps:>8,} {wall:>7.2f} {sps:>8,.0f} {cpu:>7.2f} {cpu_sps:>11,.0f} "
            f"{returns:>6.1f}  {each}"
        )
    print(
        f"(wall s and cpu s: medians of {repeats} runs; steps/s = steps / median wall s, steps/cpu-s = steps / "
        "median cpu s; return: mean of the last 100 training episodes, median over runs)"
    )


def print_ratios(rows: list[tuple[str, int, list[Result]]]) -> None:
    rates = {(label, n): median_rates(results) for label, n, results in rows}
    print()
    for (label, n_envs), (sps, cpu_sps) in rates.items():
        if label.startswith("hierac"):
            sb3_sps, sb3_cpu_sps = rates[("sb3 PPO", n_envs)]
            print(
                f"ratio {label} / sb3 PPO, n_envs {n_envs}: {sps / sb3_sps:.2f}x steps/s (wall), "
                f"{cpu_sps / sb3_cpu_sps:.2f}x steps/cpu-s"
            )


def print_environment(args: argparse.Namespace) -> None:
    import stable_baselines3

    print(f"\ncommand: {command_line(f'python {sys.argv[0]}')}")
    print(
        f"python {platform.python_version()}, torch {torch.__version__}, stable-baselines3 "
        f"{stable_baselines3.__version__}, gymnasium {gym.__version__}, numpy {np.__version__}, hierac "
        f"{hierac.__version__}, {platform.machine()}"
    )
    print(
        f"threads: torch.set_num_threads({args.threads}) for both (hierac config torch_threads={args.threads}); "
        f"torch.get_num_interop_threads() = {torch.get_num_interop_threads()}"
    )


def compare(args: argparse.Namespace) -> None:
    torch.set_num_threads(args.threads)
    load_before = os.getloadavg()
    warm_up(args)
    rows = []
    for n_envs in args.n_envs:
        steps = args.steps_1env if n_envs == 1 else args.steps
        for label, results in measure(args, n_envs, steps).items():
            rows.append((label, n_envs, results))
    print_table(rows, args.repeats)
    print_ratios(rows)
    print_environment(args)
    loads = [" ".join(f"{x:.2f}" for x in load) for load in (load_before, os.getloadavg())]
    print(f"load average (1/5/15 min) before {loads[0]}, after {loads[1]}, on {os.cpu_count()} CPUs")


def timed_phases(trainer: hierac.Trainer) -> dict[str, float]:
    """Wrap the trainer's rollout and update with wall clocks (one call each per update: no real overhead)."""
    totals = {"rollout": 0.0, "update": 0.0}

    def timed(name: str, fn: Callable) -> Callable:
        def wrapper(*a, **k):
            start = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                totals[name] += time.perf_counter() - start

        return wrapper

    trainer.collect = timed("rollout", trainer.collect)
    hierac.hppo.update = timed("update", hierac.hppo.update)  # hierac/trainer.py calls it as hppo.update
    return totals


def print_phase_split(n_envs: int, steps: int, config: dict, seed: int) -> None:
    """One unprofiled hierac run, its wall time split into rollout (``collect``) and update."""
    original_update = hierac.hppo.update
    trainer = hierac.Trainer(None, ENV_ID, seed=seed, config=config)
    totals = timed_phases(trainer)
    try:
        start = time.perf_counter()
        trainer.run(steps, verbose=0)
        wall = time.perf_counter() - start
    finally:
        hierac.hppo.update = original_update
        trainer.close()
    n = trainer.loop.steps
    print(f"hierac n_envs {n_envs}, norm_obs={config['norm_obs']}: {n:,} steps in {wall:.2f} s ({n / wall:,.0f}/s)")
    totals["other"] = wall - sum(totals.values())
    for name, seconds in totals.items():
        print(f"  {name:<8} {seconds:6.2f} s  {seconds / wall:5.1%}  {1e6 * seconds / n:6.1f} us per env step")


def profile(args: argparse.Namespace) -> None:
    """The phase split, then cProfile of hierac's ``Trainer.run`` at the first ``--n-envs``."""
    torch.set_num_threads(args.threads)
    n_envs = args.n_envs[0]
    steps = args.steps_1env if n_envs == 1 else args.steps
    config = hierac_config(n_envs, args.norm_obs == "on", args.threads)
    run_hierac(n_envs, WARMUP_ROLLOUTS * n_envs * N_STEPS, args.seed, config["norm_obs"], args.threads)
    print_phase_split(n_envs, steps, config, args.seed)

    trainer = hierac.Trainer(None, ENV_ID, seed=args.seed, config=config)
    profiler = cProfile.Profile()
    try:
        profiler.enable()
        trainer.run(steps, verbose=0)
        profiler.disable()
    finally:
        trainer.close()
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).strip_dirs().sort_stats("tottime").print_stats(args.top)
    print(f"\ncProfile of Trainer.run ({trainer.loop.steps:,} steps; the profiler slows Python-heavy code most):")
    print(out.getvalue())
    print_environment(args)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="env steps per run with n_envs > 1")
    parser.add_argument(
        "--steps-1env", type=int, default=12_800, help="env steps per run with n_envs 1 (default: 100 updates)"
    )
    parser.add_argument("--n-envs", type=int, nargs="+", default=[8, 1], help="one table row per value")
    parser.add_argument("--repeats", type=int, default=3, help="runs per measurement; the median is shown")
    parser.add_argument("--threads", type=int, default=1, help="torch.set_num_threads for both libraries")
    parser.add_argument(
        "--norm-obs", choices=("off", "on", "both"), default="off",
        help="hierac's observation normalisation: off (like SB3's PPO), on (hierac's default) or both rows",
    )  # fmt: skip
    parser.add_argument("--seed", type=int, default=0, help="seed of the first repetition (then +1 each)")
    parser.add_argument("--profile", action="store_true", help="profile hierac alone at the first --n-envs")
    parser.add_argument("--top", type=int, default=25, help="functions shown by --profile")
    args = parser.parse_args()
    if args.profile:
        profile(args)
    else:
        compare(args)


if __name__ == "__main__":
    main()
