"""Random trees of depth 4-5 with mixed node kinds: space, sampling, codec round trips and training."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import hierac
from hierac import load_tree, make_codec


def random_tree(rng: np.random.Generator, depth: int) -> dict:
    """A tree dict whose longest path has exactly ``depth`` nodes; names are unique by construction."""
    counter = iter(range(10_000))

    def node(level: int) -> dict:
        name = f"n{next(counter)}"
        if level == depth:  # a leaf: continuous or a discrete leaf
            if rng.random() < 0.5:
                params = {f"p{i}": sorted(rng.uniform(-5, 5, 2).tolist()) for i in range(rng.integers(1, 4))}
                return {"kind": "continuous", "name": name, "params": params}
            return {"kind": "discrete", "name": name, "options": {f"o{i}": None for i in range(rng.integers(2, 4))}}
        options = {"deep": node(level + 1)}  # one branch always reaches the full depth
        for i in range(rng.integers(1, 3)):
            r = rng.random()
            options[f"o{i}"] = None if r < 0.3 else node(min(depth, level + 1 + int(rng.integers(0, 2))))
        keys = list(options)
        rng.shuffle(keys)
        return {"kind": "discrete", "name": name, "options": {k: options[k] for k in keys}}

    return {"name": f"random_depth_{depth}", "root": node(1)}


class AnyActionEnv(gym.Env):
    """Accepts any action of its space; reward 1 when the action is valid and the root chose option 0."""

    def __init__(self, action_space: gym.Space):
        self.action_space = action_space
        self.observation_space = spaces.Box(-1.0, 1.0, (4,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._t = 0
        return self.np_random.uniform(-1, 1, 4).astype(np.float32), {}

    def step(self, action):
        assert self.action_space.contains(action), action
        self._t += 1
        reward = float(action[0] == 0) if isinstance(action, tuple) else 0.0
        obs = self.np_random.uniform(-1, 1, 4).astype(np.float32)
        return obs, reward, False, self._t >= 10, {}


def _close(a, b) -> bool:
    if isinstance(a, tuple):
        return isinstance(b, tuple) and len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    return np.shape(a) == np.shape(b) and np.allclose(a, b, atol=1e-4)


@pytest.mark.parametrize("seed", range(6))
def test_random_deep_tree_samples_encodes_decodes_and_trains(seed):
    rng = np.random.default_rng(seed)
    tree = load_tree(random_tree(rng, depth=4 + seed % 2))
    assert tree.depth == 4 + seed % 2
    assert {n.kind for n in tree.nodes} == {"discrete", "continuous"}
    assert any(n.kind == "discrete" and n.node.is_leaf for n in tree.nodes)  # a discrete leaf too
    space = tree.to_space()
    codec = make_codec(tree, space)
    space.seed(seed)
    for _ in range(30):
        action = space.sample()
        again = codec.encode(*codec.decode(action))
        assert space.contains(again) and _close(again, action)
    agent = hierac.train(tree, lambda: AnyActionEnv(space), total_steps=2 * 4 * 32, seed=seed, verbose=0,
                         config=dict(n_envs=4, n_steps=32))  # fmt: skip
    assert len(agent.history) == 2 and agent.history[-1]["first_ratio_max_dev"] == 0.0
    assert {f"approx_kl/{n.name}" for n in tree.nodes} <= set(agent.history[-1])
    obs, info = AnyActionEnv(space).reset(seed=0)
    assert space.contains(agent.act(obs, info))


def test_parent_conditioning_feeds_the_parent_choice_to_child_heads():
    text = """
name: cond
conditioning: parent
root:
  kind: discrete
  options:
    a: {kind: continuous, params: {x: [0, 1]}}
    b: {kind: discrete, conditioning: none, options: {u: null, v: null}}
"""
    tree = load_tree(text)
    assert [n.conditioned for n in tree.nodes] == [False, True, False]
    policy = hierac.HybridActorCritic(tree, 4)
    width = hierac.HPPOConfig().hidden_sizes[-1]  # the encoding; a conditioned head also sees the parent's one-hot
    assert policy.heads["a"].gaussian.mean.in_features == width + 2 and policy.heads["b"].logits.in_features == width
    space = tree.to_space()
    agent = hierac.train(tree, lambda: AnyActionEnv(space), total_steps=256, seed=0, verbose=0,
                         config=dict(n_envs=4, n_steps=32))  # fmt: skip
    assert agent.history[-1]["first_ratio_max_dev"] == 0.0
