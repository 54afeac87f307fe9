"""Micro-benchmarks behind the speed choices in the code (microseconds per call, median of repeats).

    python benchmarks/micro.py

- acting at rollout batch size (8 CartPole-v1 states): the numpy actor (``HybridActorCritic.actor()``)
  against a torch forward pass of the same policy (``policy(obs, ...)`` under ``torch.no_grad``);
- one step of 8 CartPole-v1 envs: ``hierac.vector.SameStepSyncVectorEnv`` against gymnasium's
  ``SyncVectorEnv`` in SAME_STEP mode (the same results; tests/test_vector.py checks it);
- gradient clipping of the CartPole policy: ``hierac.nn.clip_grad_norm`` against
  ``torch.nn.utils.clip_grad_norm_(foreach=True)``.

All with ``torch.set_num_threads(1)``, as hierac trains.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import hierac
from hierac.nn import clip_grad_norm
from hierac.vector import SameStepSyncVectorEnv

ENV_ID = "CartPole-v1"
N_ENVS = 8


def per_call_us(fn: Callable[[], object], calls: int = 2000, repeats: int = 5) -> float:
    """Median over ``repeats`` of the mean time of ``calls`` calls, after a warm-up, in microseconds."""
    for _ in range(200):
        fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - start) / calls * 1e6)
    return statistics.median(times)


def main() -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    envs = SameStepSyncVectorEnv([lambda: gym.make(ENV_ID)] * N_ENVS)
    tree = hierac.infer_tree(envs.single_action_space)
    policy = hierac.HybridActorCritic(tree, 4)
    rng = np.random.default_rng(0)
    obs = rng.standard_normal((N_ENVS, 4)).astype(np.float32)
    actor = policy.actor()
    discrete, continuous = actor(obs, None, False, rng)
    obs_t, discrete_t, continuous_t = map(torch.from_numpy, (obs, discrete, continuous))

    def torch_forward():
        with torch.no_grad():
            return policy(obs_t, None, discrete_t, continuous_t, entropy=False)

    rows = [("numpy actor, batch 8", per_call_us(lambda: actor(obs, None, False, rng))),
            ("torch forward, batch 8", per_call_us(torch_forward))]  # fmt: skip

    theirs = SyncVectorEnv([lambda: gym.make(ENV_ID)] * N_ENVS, autoreset_mode=AutoresetMode.SAME_STEP)
    actions = np.zeros(N_ENVS, dtype=np.int64)
    for vector_env, label in ((envs, "SameStepSyncVectorEnv.step, 8 envs"), (theirs, "SyncVectorEnv.step, 8 envs")):
        vector_env.reset(seed=0)
        rows.append((label, per_call_us(lambda v=vector_env: v.step(actions))))
        vector_env.close()

    params = list(policy.parameters())
    for p in params:
        p.grad = torch.randn_like(p)
    rows.append(("hierac.nn.clip_grad_norm", per_call_us(lambda: clip_grad_norm(params, 0.5))))
    rows.append(("torch clip_grad_norm_(foreach)",
                 per_call_us(lambda: torch.nn.utils.clip_grad_norm_(params, 0.5, foreach=True))))  # fmt: skip

    width = max(len(label) for label, _ in rows)
    for label, us in rows:
        print(f"{label:<{width}}  {us:8.1f} us")
    print(f"\ncommand: python benchmarks/micro.py  (torch {torch.__version__}, gymnasium {gym.__version__})")


if __name__ == "__main__":
    main()
