"""What a trained H-PPO agent's critic says at an env's time limit: V(s) of the last steps of greedy episodes
that ran to the limit, beside the episode's true return from those steps.

    python benchmarks/values_at_time_limit.py AGENT hierac_envs/Moving-v0 --episodes 200

A critic that bootstraps past a time limit the observation can see (step / limit in Moving-v0's) is trained
on targets r + gamma * V(final observation), where the final observation is a state no rollout trains on;
its values near the limit can then drift far from any return the env can pay.
"""

import argparse

import gymnasium as gym
import numpy as np
import torch

import hierac_envs  # noqa: F401  (registers the tasks)
from hierac import load_agent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("agent", help="a saved H-PPO agent (agent.pt)")
    parser.add_argument("env", help="gymnasium env id")
    parser.add_argument("--episodes", type=int, default=200, help="greedy episodes (default 200)")
    parser.add_argument("--seed", type=int, default=7000, help="reset seed of the first episode (default 7000)")
    args = parser.parse_args()
    agent = load_agent(args.agent)
    env = gym.make(args.env)
    limit = env.spec.max_episode_steps
    gamma = agent.config.gamma
    for episode in range(args.episodes):
        obs, info = env.reset(seed=args.seed + episode)
        observations, rewards, done = [obs], [], False
        while not done:
            obs, reward, terminated, truncated, info = env.step(agent.act(obs, info))
            observations.append(obs)
            rewards.append(reward)
            done = terminated or truncated
        if len(rewards) < limit:
            continue
        batch = agent.normalize(np.asarray(observations, dtype=np.float32))
        with torch.no_grad():
            values = agent.policy.value(torch.as_tensor(batch)).numpy()
        # the discounted return from step t to the limit, with no bootstrap after it
        returns = np.zeros(len(rewards))
        for t in reversed(range(len(rewards))):
            returns[t] = rewards[t] + gamma * (returns[t + 1] if t + 1 < len(rewards) else 0.0)
        print(
            f"episode {episode}: V(step {limit - 10}) {values[-11]:.2f} (return {returns[-10]:.2f}), "
            f"V(step {limit - 1}) {values[-2]:.2f} (return {returns[-1]:.2f}), V(final) {values[-1]:.2f}"
        )


if __name__ == "__main__":
    main()
