"""Continuous heads with periodic parameters: the von Mises part is a normalised density, the numpy sampler
draws from it, and its log-prob and entropy agree with torch.distributions."""

import math

import contextual
import numpy as np
import pytest
import torch

import hierac
from hierac.config import HPPOConfig
from hierac.heads import ContinuousHead
from hierac.synthetic import TREES as SYNTHETIC_TREES
from hierac.tree import SeamWarning, load_tree


def _head(params, periodic, v):
    """A head of one continuous node whose von Mises natural parameters are ``v`` in every state."""
    tree = load_tree({"name": "t", "root": {"kind": "discrete", "options": {
        "a": {"kind": "continuous", "params": params, "periodic": periodic}}}})  # fmt: skip
    head = ContinuousHead(tree.nodes[1], 4, HPPOConfig(init_log_std=-1.0))
    if not periodic:
        return head
    with torch.no_grad():
        head.von_mises.direction.weight.zero_()
        head.von_mises.direction.bias.copy_(torch.tensor(v, dtype=torch.float32))
    return head


def test_the_von_mises_density_is_normalised_and_its_entropy_and_mode_are_right():
    mu = 3.0  # close to the seam at +-pi
    head = _head({"direction": [-180, 180]}, ["direction"], [2.0 * math.cos(mu), 2.0 * math.sin(mu)])
    grid = torch.linspace(-1, 1, 20_001).unsqueeze(-1)  # normalised values a = theta / pi
    with torch.no_grad():
        log_prob, entropy = head(torch.zeros(len(grid), 4), None, grid)
    density = log_prob.exp()
    da = 2 / (len(grid) - 1)
    assert abs(float(density.sum() * da) - 1.0) < 1e-3
    assert abs(float(-(density * log_prob).sum() * da) - float(entropy[0])) < 1e-3
    reference = torch.distributions.VonMises(torch.tensor(mu), torch.tensor(2.0))
    torch.testing.assert_close(log_prob, reference.log_prob(math.pi * grid[:, 0]) + math.log(math.pi))
    greedy = head.sampler()(np.zeros((1, 4), np.float32), None, True, np.random.default_rng(0))
    assert abs(greedy[0, 0] - mu / math.pi) < 1e-6


def test_the_numpy_sampler_draws_the_density_torch_evaluates_on_a_mixed_node():
    mu = -2.9
    head = _head({"power": [0, 100], "direction": [-180, 180]}, ["direction"], [1.5 * math.cos(mu), 1.5 * math.sin(mu)])
    with torch.no_grad():
        head.gaussian.mean.bias.fill_(0.3)
    samples = head.sampler()(np.zeros((50_000, 4), np.float32), None, False, np.random.default_rng(0))
    power, direction = samples[:, 0], samples[:, 1]
    assert samples.dtype == np.float32 and direction.min() >= -1 and direction.max() <= 1
    assert abs(power.mean() - 0.3) < 0.01 and abs(power.std() - math.exp(-1.0)) < 0.01
    edges = np.linspace(-1, 1, 21)
    observed = np.histogram(direction, edges)[0] / len(direction)
    grid = torch.tensor(np.linspace(-1, 1, 20_001), dtype=torch.float32)
    action = torch.stack([torch.full_like(grid, 0.3), grid], -1)
    density = np.exp(head(torch.zeros(len(grid), 4), None, action)[0].detach().numpy() + 0.5 * math.log(2 * math.pi)
                     + (-1.0))  # fmt: skip  # divide out the Gaussian's density at its mean
    expected = [density[(grid >= lo) & (grid < hi)].mean() * (hi - lo) for lo, hi in zip(edges[:-1], edges[1:])]
    np.testing.assert_allclose(observed, expected, atol=0.005)


def test_a_sampler_follows_in_place_updates_of_the_weights():
    """The trainer builds its numpy actor once; optimiser steps must still reach every part of it."""
    head = _head({"power": [0, 1], "direction": [-180, 180]}, ["direction"], [0.0, 0.0])
    sample = head.sampler()
    x = np.zeros((20_000, 4), np.float32)
    with torch.no_grad():
        head.gaussian.log_std.bias.fill_(-3.0)  # the state-dependent log-std: its bias, as x is 0
        head.gaussian.mean.bias.fill_(0.5)
        head.von_mises.direction.bias.copy_(torch.tensor([0.0, 50.0]))  # mean direction +pi/2, concentrated
    out = sample(x, None, False, np.random.default_rng(0))
    assert abs(out[:, 0].mean() - 0.5) < 0.01 and abs(out[:, 0].std() - math.exp(-3.0)) < 0.005
    assert abs(out[:, 1].mean() - 0.5) < 0.01 and out[:, 1].std() < 0.05


def test_a_node_without_periodic_parameters_keeps_its_plain_gaussian():
    head = _head({"power": [0, 1]}, [], None)
    assert head.von_mises is None and head.gaussian.mean.out_features == 1


def test_a_periodic_angle_is_learned_where_a_gaussian_one_meets_its_seam():
    """Aim at a bearing anywhere on the circle: the von Mises head learns it everywhere; the Gaussian mean,
    which cannot wrap, is wrong on a band of bearings and greedy success stays far lower."""

    def greedy_success(periodic):
        agent = hierac.train(contextual.aim_tree(periodic), contextual.AimAtBearing, total_steps=8192, seed=0,
                             config={"learning_rate": 1e-3}, verbose=0)  # fmt: skip
        return agent.evaluate(contextual.AimAtBearing, episodes=500, seed=1)["success_rate"]

    assert greedy_success(periodic=True) >= 0.95
    with pytest.warns(SeamWarning, match=r"root\.params\.angle: bounds \[-3\.14159, 3\.14159\] span one full turn"):
        assert greedy_success(periodic=False) < 0.75  # 0.54 here: far below the von Mises head's


def test_the_std_cap_keeps_the_greedy_turn_on_a_bound_where_the_samples_pay():
    def success(max_std):
        agent = hierac.train(contextual.TurnAround.tree, contextual.TurnAround, total_steps=20_000, seed=0,
                             config={"max_std": max_std}, verbose=0)  # fmt: skip
        return [agent.evaluate(contextual.TurnAround, episodes=300, seed=1, deterministic=d)["success_rate"]
                for d in (True, False)]  # fmt: skip

    uncapped, sampled = success(max_std=None)
    assert sampled > 0.9 and uncapped < sampled - 0.2  # 0.99 and 0.72 here: the std grew until the samples sit on
    # the bounds, where the greedy action, the mean, is not
    greedy, _ = success(max_std=1.0)
    assert greedy > 0.8 and greedy > uncapped + 0.1  # 0.91 here: capped, the mean had to go to a bound


@pytest.mark.parametrize(("raw_log_std", "std"), [(-20.0, 0.05), (3.0, 0.8)])
def test_the_gaussian_std_has_a_floor_and_a_cap_in_the_loss_and_in_the_sampler(raw_log_std, std):
    tree = load_tree({"name": "t", "root": {"kind": "discrete", "options": {
        "a": {"kind": "continuous", "params": {"power": [0, 1]}}}}})  # fmt: skip
    head = ContinuousHead(tree.nodes[1], 4, HPPOConfig(init_log_std=-1.0, min_std=0.05, max_std=0.8))
    with torch.no_grad():  # far below the floor (a sharpening entropy penalty) or above the cap (an entropy bonus)
        head.gaussian.log_std.bias.fill_(raw_log_std)
    log_prob, entropy = head(torch.zeros(3, 4), None, torch.full((3, 1), 0.3))
    torch.testing.assert_close(entropy, torch.full((3,), 0.5 + 0.5 * math.log(2 * math.pi) + math.log(std)))
    torch.testing.assert_close(log_prob, torch.distributions.Normal(0.0, std).log_prob(torch.full((3,), 0.3)))
    samples = head.sampler()(np.zeros((20_000, 4), np.float32), None, False, np.random.default_rng(0))
    assert abs(samples.std() - std) < 0.04 * std


def test_a_gaussian_std_without_a_cap_follows_the_network():
    tree = load_tree({"name": "t", "root": {"kind": "discrete", "options": {
        "a": {"kind": "continuous", "params": {"power": [0, 1]}}}}})  # fmt: skip
    head = ContinuousHead(tree.nodes[1], 4, HPPOConfig(max_std=None))
    with torch.no_grad():
        head.gaussian.log_std.bias.fill_(1.0)
    _, entropy = head(torch.zeros(3, 4), None, torch.zeros(3, 1))
    torch.testing.assert_close(entropy, torch.full((3,), 1.5 + 0.5 * math.log(2 * math.pi)))


def test_a_state_dependent_std_follows_the_state_in_the_loss_and_in_the_sampler():
    tree = load_tree({"name": "t", "root": {"kind": "discrete", "options": {
        "a": {"kind": "continuous", "params": {"power": [0, 1]}}}}})  # fmt: skip
    head = ContinuousHead(tree.nodes[1], 2, HPPOConfig(state_std=True, init_log_std=-0.7))
    with torch.no_grad():
        head.gaussian.mean.weight.zero_()
        head.gaussian.log_std.weight.copy_(torch.tensor([[1.0, 0.0]]))  # log-std = -0.7 + x_0
    x = torch.tensor([[0.0, 0.0], [-1.0, 0.0]])
    log_prob, entropy = head(x, None, torch.full((2, 1), 0.3))
    reference = torch.distributions.Normal(torch.zeros(2), torch.tensor([-0.7, -1.7]).exp())
    torch.testing.assert_close(log_prob, reference.log_prob(torch.full((2,), 0.3)))
    torch.testing.assert_close(entropy, reference.entropy())
    samples = head.sampler()(np.repeat(x.numpy(), 20_000, axis=0), None, False, np.random.default_rng(0))
    assert abs(samples[:20_000].std() - math.exp(-0.7)) < 0.01 and abs(samples[20_000:].std() - math.exp(-1.7)) < 0.005


def test_a_state_independent_log_std_past_the_cap_comes_back_under_it():
    # started above the cap: the clamp passes it no gradient, so only the step after each update brings it back
    config = {"state_std": False, "init_log_std": 0.0, "max_std": 0.5, "learning_rate": 1e-3}
    agent = hierac.train(SYNTHETIC_TREES["aim"], "hierac_synthetic/Aim-v0", total_steps=20_000, seed=0,
                         config=config, verbose=0)  # fmt: skip
    log_std = agent.policy.heads["aim"].gaussian.log_std
    assert float(log_std.detach().max()) < math.log(0.5) - 0.1  # -0.88 here; left past the cap it stays at 0
