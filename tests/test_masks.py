"""Action masks in every convention: read into rows, intersected, checked; never a masked option taken in
training (H-PPO and a baseline) or evaluation, through wrappers and vector envs."""

import functools

import gymnasium as gym
import masked_envs
import numpy as np
import pytest
from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv

import hierac
from hierac import load_tree
from hierac.masks import ActionMaskError, read_masks
from hierac.spaces import Layout

THREE = load_tree("""
name: three
root:
  kind: discrete
  options:
    move:
      kind: discrete
      options:
        dash: {kind: continuous, params: {power: [0, 100]}}
        turn: {kind: continuous, params: {direction: [-180, 180]}}
    wait: null
    shoot: {kind: discrete, options: {left: null, centre: null, right: null}}
""")
FAST = dict(n_envs=2, n_steps=32, n_epochs=2, hidden_sizes=(16,))


def test_per_node_masks_from_vector_info():
    layout = Layout(THREE)
    lists = np.empty(3, dtype=object)  # per-env Python lists, gathered by a vector env; 0 where an env sent none
    lists[:] = [[True, False, True], 0, [False, True, True]]
    info = {"action_masks": {"action": lists, "_action": np.array([True, False, True])}}
    assert read_masks(layout, info, 3)[:, :3].tolist() == [[True, False, True], [True] * 3, [False, True, True]]
    assert layout.mask_slices == {"action": slice(0, 3), "move": slice(3, 5), "shoot": slice(5, 8)}
    info = {"action_masks": {"action": np.array([[True, False, True], [True, True, True]]),
                             "_action": np.array([True, False])}}  # fmt: skip
    masks = read_masks(layout, info, 2)
    assert masks.shape == (2, 8)
    assert masks[0].tolist() == [True, False, True] + [True] * 5
    assert masks[1].all()  # env 1 did not report a mask
    assert read_masks(layout, {}, 2) is None


def test_every_convention_is_intersected_in_the_flat_tree_order():
    layout = Layout(THREE)
    flat = np.ones((1, 8), bool)
    flat[0, 5] = False  # shoot.left, in the flat (concatenated) form
    obs = {"observation": np.zeros((1, 2)), "action_mask": np.array([[1, 1, 1, 1, 1, 1, 0, 1]], np.int8)}
    info = {"action_masks": {"action": np.array([[True, True, False]])}, "action_mask": flat}
    method = ({"move": np.array([False, True])},)
    masks = read_masks(layout, info, 1, step=3, obs=obs, method=method)
    assert masks[0].tolist() == [True, True, False, False, True, False, False, True]


def test_wrong_shapes_and_closed_nodes_name_the_node_step_and_env():
    layout = Layout(THREE)
    with pytest.raises(ActionMaskError, match=r"names 'kick', which is not a discrete node"):
        read_masks(layout, {"action_masks": {"kick": np.ones((2, 2), bool)}}, 2)
    with pytest.raises(ActionMaskError, match=r"\['action'\] at step 7 has 2 entries per env .*node 'action' has 3"):
        read_masks(layout, {"action_masks": {"action": np.ones((2, 2), bool)}}, 2, step=7)
    with pytest.raises(ActionMaskError, match=r"env 1's action_masks\(\) at step 4 has 5 entries per env .*needs 8"):
        read_masks(layout, {}, 2, step=4, method=(np.ones(8), np.ones(5)))
    with pytest.raises(ActionMaskError, match=r"info\['action_mask'\] has 3 entries per env"):
        read_masks(layout, {"action_mask": np.ones((2, 3))}, 2)
    lists = np.empty(2, dtype=object)  # how a vector env gathers per-env lists
    lists[:] = [[True, True, False], [True, False]]
    with pytest.raises(ActionMaskError, match=r"\['action'\] has 2 entries in env 1; node 'action' has 3 options"):
        read_masks(layout, {"action_masks": {"action": lists}}, 2)
    closed = {"action_masks": {"move": np.array([[True, True], [False, False]])}}
    with pytest.raises(ActionMaskError, match=r"node 'move' .* at step 9 masks out every option in env \[1\]"):
        read_masks(layout, closed, 2, step=9)
    # a node that no allowed path reaches may be closed: 'move' is masked at the root
    unreachable = {"action_masks": {"action": np.array([[False, True, True]]), "move": np.array([[False, False]])}}
    assert read_masks(layout, unreachable, 1) is not None


@pytest.mark.parametrize(
    ("convention", "kind"),
    [*((c, "discrete") for c in masked_envs.CONVENTIONS),
     ("method", "multidiscrete"), ("info_flat", "multidiscrete"), ("info", "multidiscrete"),
     ("info", "product"), ("obs", "product"), ("method", "product")],
)  # fmt: skip
def test_no_masked_option_is_taken_in_training_or_evaluation(convention, kind):
    make = functools.partial(masked_envs.make, convention, kind)
    agent = hierac.train(None, make, total_steps=256, seed=0, config=FAST, verbose=0)
    for deterministic in (True, False):
        env = make()
        agent.evaluate(env, episodes=4, deterministic=deterministic, seed=1)
        assert env.unwrapped.taken > 0
    env = make()
    obs, info = env.reset(seed=2)
    for _ in range(20):  # act() on one env: the info and observation conventions
        if convention == "method":
            info = {"action_masks": env.unwrapped.action_masks()}
        obs, *_, info = env.step(agent.act(obs, info, deterministic=False))


@pytest.mark.parametrize("vector", [SyncVectorEnv, AsyncVectorEnv])
def test_the_mask_method_is_found_through_vector_envs(vector):
    envs = vector([functools.partial(masked_envs.make, "method")] * 2, autoreset_mode=AutoresetMode.NEXT_STEP)
    try:
        agent = hierac.train(None, envs, total_steps=128, seed=0, config=FAST, verbose=0)
        agent.evaluate(envs, episodes=4)
    finally:
        envs.close()


@pytest.mark.parametrize("convention", ["info", "method", "obs"])
def test_a_baseline_never_takes_a_masked_option(convention):
    make = functools.partial(masked_envs.make, convention)
    config = dict(n_envs=2, learning_starts=32, batch_size=16, buffer_size=256, hidden_sizes=(16,))
    agent = hierac.train(None, make, total_steps=200, seed=0, algo="dqn", config=config, verbose=0)
    agent.evaluate(make, episodes=4, deterministic=False, seed=1)


class _CheckedTaxi(gym.Wrapper):
    """Gymnasium's Taxi, failing when an action its ``info["action_mask"]`` masks is taken."""

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._mask = info["action_mask"]
        return obs, info

    def step(self, action):
        if not self._mask[action]:
            raise masked_envs.MaskedTaskError(f"Taxi action {action} was masked ({self._mask.tolist()})")
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._mask = info["action_mask"]
        return obs, reward, terminated, truncated, info


def test_taxi_info_action_mask_and_its_discrete_observation():
    make = lambda: _CheckedTaxi(gym.make("Taxi-v4", max_episode_steps=20))  # noqa: E731
    agent = hierac.train(None, make, total_steps=256, seed=0, config=FAST, verbose=0)
    assert agent.obs_size == 500  # a whole-observation Discrete is a state index: one-hot
    assert agent.evaluate(make, episodes=4, deterministic=False, seed=1)["episodes"] == 4
