"""H-PPO maths: GAE, the per-node ratios, gradients of inactive and masked nodes."""

import math

import contextual
import numpy as np
import pytest
import torch

from hierac import HPPOConfig, HybridActorCritic, Trainer, compute_gae, hppo, load_tree


def test_gae_analytic_with_termination_and_truncation():
    gamma = 0.9
    rewards = np.ones((3, 1), np.float32)
    zeros = np.zeros((3, 1), np.float32)
    # no episode end, V = 0, lambda = 1: the advantage is the discounted return
    adv, ret = compute_gae(rewards, zeros, zeros, zeros, zeros, gamma, 1.0)
    np.testing.assert_allclose(adv[:, 0], [1 + 0.9 + 0.81, 1 + 0.9, 1], rtol=1e-6)
    np.testing.assert_allclose(ret, adv)
    # terminated at t=1: no bootstrap, chain cut
    ended = np.array([[0], [1], [0]], np.float32)
    adv, _ = compute_gae(rewards, zeros, np.full((3, 1), 5.0, np.float32), ended, ended, gamma, 1.0)
    np.testing.assert_allclose(adv[:, 0], [1 + 0.9 * 5 - 0 + 0.9 * (1 - 0) * 1, 1, 1 + 0.9 * 5], rtol=1e-6)
    # truncated at t=1 with V(final obs) = 5: bootstrap, chain cut
    next_values = np.array([[0], [5], [0]], np.float32)
    adv, _ = compute_gae(rewards, zeros, next_values, zeros, ended, gamma, 1.0)
    np.testing.assert_allclose(adv[:, 0], [1 + 0.9 * 5.5, 1 + 0.9 * 5, 1], rtol=1e-6)
    # lambda = 0: one-step TD errors
    values = np.array([[1.0], [2.0], [3.0]], np.float32)
    next_values = np.array([[2.0], [3.0], [4.0]], np.float32)
    adv, ret = compute_gae(rewards, values, next_values, zeros, zeros, gamma, 0.0)
    np.testing.assert_allclose(adv[:, 0], 1 + 0.9 * next_values[:, 0] - values[:, 0], rtol=1e-6)
    np.testing.assert_allclose(ret, adv + values, rtol=1e-6)


def _gae_by_sums(rewards, values, next_values, terminated, done, gamma, lam):
    """A_t = sum_k (gamma lambda)^k delta_{t+k}, summed until the episode ends: a plain double loop."""
    T, N = rewards.shape
    out = np.zeros((T, N))
    for n in range(N):
        for t in range(T):
            total, weight = 0.0, 1.0
            for k in range(t, T):
                delta = rewards[k, n] + gamma * next_values[k, n] * (1 - terminated[k, n]) - values[k, n]
                total += weight * delta
                if done[k, n]:
                    break
                weight *= gamma * lam
            out[t, n] = total
    return out


def test_gae_matches_a_plain_loop_with_random_episode_ends():
    rng = np.random.default_rng(0)
    T, N = 40, 5
    rewards, values, next_values = (rng.normal(size=(T, N)).astype(np.float32) for _ in range(3))
    terminated = (rng.random((T, N)) < 0.1).astype(np.float32)
    truncated = (rng.random((T, N)) < 0.1).astype(np.float32)
    done = np.maximum(terminated, truncated)
    adv, _ = compute_gae(rewards, values, next_values, terminated, done, 0.97, 0.9)
    np.testing.assert_allclose(adv, _gae_by_sums(rewards, values, next_values, terminated, done, 0.97, 0.9),
                               rtol=1e-4, atol=1e-5)  # fmt: skip


def _trainer(**config):
    return Trainer(contextual.THREE_LEVEL_TREE, contextual.ThreeLevelOneOf, seed=0,
                   config=HPPOConfig(n_envs=4, n_steps=64, **config))  # fmt: skip


@pytest.mark.parametrize("ratio", ["per_node", "joint"])
def test_ratio_is_exactly_one_on_the_first_minibatch(ratio):
    trainer = _trainer(ratio=ratio)
    for _ in range(3):  # also after updates have changed the policy
        diagnostics = hppo.update(trainer.policy, trainer.optimizer, trainer.collect(), trainer.config)
        assert diagnostics["first_ratio_max_dev"] == 0.0
        assert diagnostics["ratio_max_dev"] > 0.0  # later minibatches did move the policy
    trainer.close()


def _updated(progress=0.0, **config):
    """The policy's parameters and its entropies after one update at ``progress`` of training (no entropy
    pull unless ``target_entropy`` is given)."""
    trainer = _trainer(**{"target_entropy": None, **config})
    batch = trainer.collect()
    torch.manual_seed(1)  # the same minibatch shuffles
    hppo.update(trainer.policy, trainer.optimizer, batch, trainer.config, progress)
    with torch.no_grad():
        out = trainer.policy(batch.obs, batch.masks, batch.discrete, batch.continuous)
        entropy = (out.entropy * out.active).sum(0) / out.active.sum(0)  # per node, over its active steps
    trainer.close()
    return torch.cat([p.detach().reshape(-1) for p in trainer.policy.parameters()]), entropy


def test_entropy_weights_reach_the_update():
    plain, plain_entropy = _updated(ent_coef=0.0)
    late = {"ent_coef": 0.5, "ent_stop_frac": 0.5, "late_ent_coef": 0.0}
    torch.testing.assert_close(_updated(0.5, **late)[0], plain, rtol=0, atol=0)  # late weight 0: no bonus at all
    assert not torch.allclose(_updated(0.0, **late)[0], plain)
    annealed = {"ent_coef": 0.5, "anneal_ent": True, "ent_stop_frac": 1.0}
    assert not torch.allclose(_updated(0.5, **annealed)[0], _updated(0.0, **annealed)[0])
    # a negative late weight sharpens every node: lower entropy than after the same update without it (no global
    # clip here: the Gaussians' state-dependent log-stds have large entropy gradients that would take all of it)
    _, plain_entropy = _updated(ent_coef=0.0, max_grad_norm=1e6)
    _, sharpened = _updated(0.5, **{**late, "late_ent_coef": -0.5}, max_grad_norm=1e6)
    assert (sharpened < plain_entropy).all(), (sharpened, plain_entropy)


def test_entropy_band_goes_linearly_from_start_to_end():
    config = HPPOConfig(target_entropy=(0.6, 0.1), entropy_ceiling=(1.0, 0.3), target_entropy_until=1.0)
    np.testing.assert_allclose([hppo.entropy_band(config, p) for p in (0.0, 0.5, 1.0)],
                               [(0.6, 1.0), (0.35, 0.65), (0.1, 0.3)])  # fmt: skip
    held = HPPOConfig(target_entropy=(0.6, 0.1), entropy_ceiling=None, target_entropy_until=0.5)
    np.testing.assert_allclose([hppo.entropy_band(held, p) for p in (0.25, 0.5, 0.9)],
                               [(0.35, 0.35), (0.1, 0.1), (0.1, 0.1)])  # fmt: skip
    # a ceiling that ends below the floor is the floor there
    crossing = HPPOConfig(target_entropy=(0.5, 0.2), entropy_ceiling=(1.0, 0.0), target_entropy_until=1.0)
    np.testing.assert_allclose(hppo.entropy_band(crossing, 1.0), (0.2, 0.2))
    assert hppo.entropy_band(HPPOConfig(target_entropy=None), 0.5) is None
    for key in ("target_entropy", "entropy_ceiling"):
        with pytest.raises(ValueError, match=key):
            HPPOConfig(**{key: (0.5, 1.5)})
    # a ceiling on a schedule of its own
    late = HPPOConfig(target_entropy=(0.8, 0.0), entropy_ceiling=(1.0, 0.0), target_entropy_until=0.5,
                      entropy_ceiling_until=1.0)  # fmt: skip
    np.testing.assert_allclose([hppo.entropy_band(late, p) for p in (0.0, 0.25, 0.5, 0.75, 1.0)],
                               [(0.8, 1.0), (0.4, 0.75), (0.0, 0.5), (0.0, 0.25), (0.0, 0.0)])  # fmt: skip
    # the default ceiling leaves only the floor, gone from target_entropy_until on
    defaults = HPPOConfig()
    np.testing.assert_allclose([hppo.entropy_band(defaults, p) for p in (0.0, 0.25, 0.5, 1.0)],
                               [(0.8, 1.0), (0.4, 1.0), (0.0, 1.0), (0.0, 1.0)])  # fmt: skip


def test_inside_the_band_there_is_no_pull():
    # the band [0, 1] holds every entropy: the update is the one without a pull, to the bit
    banded, _ = _updated(target_entropy=(0.0, 0.0), entropy_ceiling=(1.0, 1.0), entropy_pull=50.0)
    torch.testing.assert_close(banded, _updated()[0], rtol=0, atol=0)


def test_the_pull_moves_discrete_entropies_toward_the_target():
    # the same update pulled toward 1 (uniform) and toward 0 (deterministic), against no pull
    _, free = _updated(max_grad_norm=1e6)
    _, opened = _updated(target_entropy=(1.0, 1.0), entropy_pull=50.0, max_grad_norm=1e6)
    _, sharpened = _updated(target_entropy=(0.0, 0.0), entropy_ceiling=None, entropy_pull=50.0, max_grad_norm=1e6)
    discrete = [
        i for i, info in enumerate(load_tree(contextual.THREE_LEVEL_TREE).head_nodes) if info.kind == "discrete"
    ]
    assert (opened[discrete] > free[discrete]).all(), (opened, free)
    assert (sharpened[discrete] < free[discrete]).all(), (sharpened, free)


def _pull_on_a_starved_option(**config):
    """The gradient the pull adds to the root's logit of its third option, started near probability 0 with
    the other two even, under a floor of 0.5 on every discrete node: the root's normalised entropy, about
    0.63, is above it; its least option's share, about 0.0005, far below."""
    trainer = _trainer(target_entropy=(0.5, 0.5), entropy_pull=50.0, **config)
    root = trainer.policy.heads["action"]
    with torch.no_grad():
        root.logits.weight.zero_()
        root.logits.bias.copy_(torch.tensor([4.0, 4.0, -4.0]))
    batch = trainer.collect()
    names = [info.name for info in trainer.policy.tree.head_nodes]
    grads = []
    for band in (hppo.entropy_band(trainer.config), None):
        root.logits.bias.grad = None
        loss, _ = hppo.hppo_loss(trainer.policy, batch, trainer.config, hppo.entropy_weights(trainer.config, names),
                                 band)  # fmt: skip
        loss.backward()
        grads.append(root.logits.bias.grad.clone())
    trainer.close()
    return grads[0] - grads[1]


def test_a_floor_on_the_least_option_lifts_an_option_that_an_entropy_floor_leaves_starved():
    assert (_pull_on_a_starved_option(pull_measure="entropy") == 0).all()  # the entropy is above the floor: no pull
    for measure in ("least_option", "least_option_log", "least_used_log", "least_used_gated"):
        pull = _pull_on_a_starved_option(pull_measure=measure)
        assert pull[2] < 0, (measure, pull)  # gradient descent raises the starved option's logit


def test_the_log_least_option_is_log_k_over_the_least_options_surprisal():
    trainer = _trainer(pull_measure="least_option_log", target_entropy=(0.5, 0.5))
    root = trainer.policy.heads["action"]
    names = [info.name for info in trainer.policy.tree.head_nodes]
    for bias in ([0.0, 0.0, 0.0], [1.0, 2.0, -3.0]):
        with torch.no_grad():
            root.logits.weight.zero_()
            root.logits.bias.copy_(torch.tensor(bias))
        batch = trainer.collect()
        weights, band = hppo.entropy_weights(trainer.config, names), hppo.entropy_band(trainer.config)
        _, diagnostics = hppo.hppo_loss(trainer.policy, batch, trainer.config, weights, band)
        least = torch.softmax(torch.tensor(bias), -1).min()
        expected = np.log(3) / -least.log()  # 1 for uniform
        np.testing.assert_allclose(diagnostics["least_option"][names.index("action")], expected, rtol=1e-5)
    trainer.close()


def _root_choosing(steps):
    """The three-level tree's policy, the column of its root ``action`` and a ``choosing`` of ``steps`` steps on
    each of which the root alone chose."""
    policy = HybridActorCritic(load_tree(contextual.THREE_LEVEL_TREE), 3)
    column = [info.name for info in policy.layout.head_nodes].index("action")
    choosing = torch.zeros(steps, len(policy.layout.head_nodes))
    choosing[:, column] = 1.0
    return policy, column, choosing


def _at_root(policy, column, probs):
    """``option_probs`` with the root's (B, k) probabilities and None for every other node."""
    return tuple(probs if i == column else None for i in range(len(policy.layout.head_nodes)))


def test_least_option_is_one_for_uniform_and_counts_only_open_options():
    policy, column, _ = _root_choosing(2)
    layout = policy.layout
    head = policy.heads["action"]
    with torch.no_grad():
        head.logits.weight.zero_()
        head.logits.bias.copy_(torch.tensor([0.0, 0.0, -20.0]))
    x = torch.zeros(2, head.logits.in_features)
    mask = torch.tensor([[True, True, True], [True, True, False]])
    masks = torch.ones(2, layout.n_mask, dtype=torch.bool)
    masks[:, layout.mask_slices["action"]] = mask
    with torch.no_grad():
        for given, expected in ((masks, [0.0, 1.0]), (None, [0.0, 0.0])):  # a masked option is not counted
            probs = head.option_probs(x, None if given is None else mask)
            least = hppo.least_options(policy, _at_root(policy, column, probs), given, 2)
            np.testing.assert_allclose(least[:, column], expected, atol=1e-6)
            assert (least[:, [i for i in range(len(layout.head_nodes)) if i != column]] == 0).all()


def test_least_used_measures_use_over_the_states_not_randomness_in_each():
    policy, column, choosing = _root_choosing(4)
    layout = policy.layout

    def measure(probs, masks=None):
        option_probs = _at_root(policy, column, torch.tensor(probs))
        return hppo.least_used_log(policy, option_probs, masks, choosing)[column].item()

    certain = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]  # each option in its states
    np.testing.assert_allclose(measure([[1 / 3] * 3] * 4), 1.0, rtol=1e-6)  # uniform
    np.testing.assert_allclose(measure(certain), np.log(3) / np.log(4), rtol=1e-6)  # the least used: 1 step in 4
    assert measure([[1.0, 0.0, 0.0]] * 4) < 0.02  # one option everywhere: the others never used
    masks = torch.ones(4, layout.n_mask, dtype=torch.bool)
    masks[:, layout.mask_slices["action"].start + 2] = False  # the third option closed everywhere: K = 2
    halves = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
    np.testing.assert_allclose(measure(halves, masks), 1.0, rtol=1e-6)
    masks[:2, layout.mask_slices["action"].start + 1] = False  # the second open on the last two steps alone
    np.testing.assert_allclose(measure(halves, masks), 1.0, rtol=1e-6)  # used on every step it was open
    choosing[1:, column] = 0.0  # only the first step chose: the second option was never open there
    np.testing.assert_allclose(measure(halves, masks), 0.0, atol=1e-6)  # one option open: log 1 = 0


def test_the_gated_use_floor_measures_the_least_used_option_in_each_state_under_the_gate():
    policy, column, choosing = _root_choosing(4)
    probs = torch.tensor([[0.8, 0.1, 0.1], [0.1, 0.8, 0.1], [0.1, 0.1, 0.8], [0.8, 0.1, 0.1]])

    def measure(gate):
        return hppo.least_used_log(policy, _at_root(policy, column, probs), None, choosing, gate)[column].item()

    used = np.log(3) / -np.log(0.275)  # the second option's share (0.1 + 0.8 + 0.1 + 0.1) / 4, the least
    np.testing.assert_allclose(measure(None), used, rtol=1e-6)
    np.testing.assert_allclose(measure(0.8), used, rtol=1e-6)  # over the gate: the use measure itself
    in_states = np.log(3) / np.log(10)  # log k / -log p where it has 0.1; 1 (the cap) where it has 0.8
    np.testing.assert_allclose(measure(0.9), (3 * in_states + 1) / 4, rtol=1e-6)


def test_open_log_sizes_count_the_options_a_mask_leaves():
    policy = HybridActorCritic(load_tree(contextual.THREE_LEVEL_TREE), 3)
    layout = policy.layout
    masks = torch.ones(2, layout.n_mask, dtype=torch.bool)
    masks[1, layout.mask_slices["pick"]] = torch.tensor([False, True, False])  # one option left: no choice
    sizes = hppo.open_log_sizes(policy, masks)
    names = [info.name for info in layout.head_nodes]
    np.testing.assert_allclose(sizes[:, names.index("pick")], [np.log(3), 0.0], atol=1e-6)
    np.testing.assert_allclose(sizes[:, names.index("left")], [0.0, 0.0])
    np.testing.assert_allclose(hppo.open_log_sizes(policy, None)[0, names.index("pick")], np.log(3), atol=1e-6)


def test_entropy_weights_per_node_and_phase():
    config = HPPOConfig(ent_coef={"b": 0.2}, anneal_ent=True, ent_stop_frac=0.5, late_ent_coef={"a": -0.1})
    names = ["a", "b", "c"]
    torch.testing.assert_close(hppo.entropy_weights(config, names, 0.0), torch.tensor([0.0, 0.2, 0.0]))
    torch.testing.assert_close(hppo.entropy_weights(config, names, 0.25), torch.tensor([0.0, 0.15, 0.0]))
    torch.testing.assert_close(hppo.entropy_weights(config, names, 0.5), torch.tensor([-0.1, 0.0, 0.0]))


@pytest.mark.parametrize(
    ("anneal", "frac", "late", "expected"),
    [(False, 1.0, 0.0, [1.0] * 4), (True, 1.0, 0.0, [1.0, 0.75, 0.5, 0.25]), (True, 0.5, 0.0, [1.0, 0.75, 0.0, 0.0]),
     (False, 0.75, 0.0, [1.0, 1.0, 1.0, 0.0]), (True, 0.5, -0.1, [1.0, 0.75, -1.0, -1.0])],
)  # fmt: skip
def test_entropy_weights_follow_the_schedule(anneal, frac, late, expected):
    trainer = _trainer(ent_coef=0.1, anneal_ent=anneal, ent_stop_frac=frac, late_ent_coef=late)
    agent = trainer.run(4 * 256, verbose=0)
    trainer.close()
    for name in ("action", "left"):
        weights = [row[f"ent_coef/{name}"] for row in agent.history]
        np.testing.assert_allclose(weights, [0.1 * e for e in expected], rtol=1e-6)


def _loss_and_grads(policy, batch, config):
    policy.zero_grad()
    ent = torch.full((len(policy.tree.nodes),), 0.01)
    loss, _ = hppo.hppo_loss(policy, batch, config, ent)
    loss.backward()
    return loss.detach(), {name: p.grad for name, p in policy.named_parameters()}


@pytest.mark.parametrize("mean_bound_coef", [0.0, 3.0])
def test_inactive_nodes_get_no_gradient_and_never_enter_a_ratio(mean_bound_coef):
    trainer = _trainer(mean_bound_coef=mean_bound_coef)
    batch = trainer.collect()
    index = torch.nonzero(batch.discrete[:, 0] == 0).squeeze(-1)  # steps where the root chose "move"
    mb = batch.select(index)
    layout = trainer.policy.layout
    pick, wait_branch = layout.tree.node_index["pick"], layout.tree.node_index["move"]
    loss, grads = _loss_and_grads(trainer.policy, mb, trainer.config)
    # "pick" was never on the executed path in this minibatch: exactly zero gradient on its head
    assert all(g is None or torch.count_nonzero(g) == 0 for n, g in grads.items() if n.startswith("heads.pick."))
    assert any(torch.count_nonzero(g) > 0 for n, g in grads.items() if n.startswith("heads.move."))
    # garbage old log-probs of inactive nodes change nothing: they never enter a ratio
    active = trainer.policy(mb.obs, mb.masks, mb.discrete, mb.continuous).active
    assert not active[:, pick].any() and active[:, wait_branch].all()
    corrupted = mb._replace(log_prob=torch.where(active, mb.log_prob, torch.full_like(mb.log_prob, float("nan"))))
    loss2, grads2 = _loss_and_grads(trainer.policy, corrupted, trainer.config)
    assert torch.isfinite(loss2) and loss2 == loss
    for name, g in grads.items():
        if g is not None:
            assert torch.equal(g, grads2[name]), name
    trainer.close()


def test_the_entropy_diagnostic_is_each_nodes_own_over_its_active_steps():
    trainer = _trainer()
    batch = trainer.collect()
    ent = torch.zeros(len(trainer.policy.tree.nodes))
    _, diag = hppo.hppo_loss(trainer.policy, batch, trainer.config, ent)
    active = trainer.policy(batch.obs, batch.masks, batch.discrete, batch.continuous).active
    pick = trainer.policy.layout.tree.node_index["pick"]
    assert 0 < active[:, pick].float().mean() < 1  # a node on only part of the batch
    _, own = hppo.hppo_loss(trainer.policy, batch.select(torch.nonzero(active[:, pick]).squeeze(-1)),
                            trainer.config, ent)  # fmt: skip
    # the same on the whole batch as on the node's steps alone: not scaled by the node's share of the batch
    torch.testing.assert_close(diag["entropy"][pick], own["entropy"][pick])
    trainer.close()


@pytest.mark.parametrize("margin", [0.0, 1.0])
def test_a_mean_past_its_bound_is_pulled_back_on_the_nodes_active_steps_and_one_inside_is_left_alone(margin):
    tree = load_tree("name: b\nroot: {kind: discrete, options: {a: {kind: continuous, params: {p: [0, 1], "
                     "q: [-2, 2]}}, b: null}}")  # fmt: skip
    torch.manual_seed(0)
    policy = HybridActorCritic(tree, 3, HPPOConfig(mean_bound_margin=margin))
    mean, log_std = policy.heads["a"].gaussian.mean, policy.heads["a"].gaussian.log_std
    with torch.no_grad():
        mean.weight.zero_()
        mean.bias.copy_(torch.tensor([1.5, 0.5]))  # p's mean 0.5 past its upper bound, q's inside
        log_std.weight.zero_()
        log_std.bias.fill_(math.log(0.2))  # std 0.2: with the margin, p's excess is 0.5 - 0.2 = 0.3
    excess = 0.5 - margin * 0.2
    batch = _sampled_batch(policy, 256)
    ent = torch.zeros(len(policy.layout.head_nodes))
    a = [info.name for info in policy.layout.head_nodes].index("a")
    share = policy(batch.obs, None, batch.discrete, batch.continuous).active[:, a].float().mean()
    assert 0 < share < 1
    losses = []
    for coef in (0.0, 2.0):
        policy.zero_grad()
        loss, _ = hppo.hppo_loss(policy, batch, HPPOConfig(mean_bound_coef=coef, mean_bound_margin=margin), ent)
        loss.backward()
        losses.append((loss.detach(), mean.bias.grad.clone(), log_std.bias.grad.clone()))
    (plain, plain_grad, plain_std_grad), (bounded, bounded_grad, bounded_std_grad) = losses
    # 2 * excess^2 on the steps where "a" was chosen, over the batch
    torch.testing.assert_close(bounded - plain, 2.0 * excess**2 * share)
    # d/d mean of 2 (mean - 1 - margin * std)^2 is 4 * excess on p; nothing on q
    torch.testing.assert_close(bounded_grad - plain_grad, torch.tensor([4.0 * excess * share, 0.0]))
    torch.testing.assert_close(bounded_std_grad, plain_std_grad)  # the std is not widened to make room


@pytest.mark.parametrize("options", [1, 10])  # one Gaussian head, and ten evaluated as one batched group
@pytest.mark.parametrize("encoder", [False, True])
def test_the_bound_penalty_moves_the_mean_layers_and_the_encoder_only_when_asked(options, encoder):
    heads = {f"o{i}": {"kind": "continuous", "params": {"f": [-1, 1]}} for i in range(options)}
    tree = load_tree({"name": "w", "root": {"kind": "discrete", "options": {**heads, "stop": None}}})
    torch.manual_seed(0)
    policy = HybridActorCritic(tree, 3, HPPOConfig(mean_bound_margin=0.0, mean_bound_encoder=encoder))
    assert len(policy.groups) == (options > 1)
    with torch.no_grad():
        for i in range(options):
            policy.heads[f"o{i}"].gaussian.mean.bias.fill_(2.0)  # every mean past its bound
    batch = _sampled_batch(policy, 256)
    out = policy(batch.obs, None, batch.discrete, batch.continuous, excess=True)
    (out.excess * out.active).sum().backward()
    gaussian = [k for k, info in enumerate(policy.layout.head_nodes) if info.kind == "continuous"]
    assert (out.excess[:, gaussian][out.active[:, gaussian]] > 0).all()
    for i in range(options):
        assert policy.heads[f"o{i}"].gaussian.mean.bias.grad.abs().sum() > 0
    encoder_moved = any(p.grad is not None and p.grad.abs().sum() > 0 for p in policy.encoder.parameters())
    assert encoder_moved == encoder


TREE = load_tree(contextual.THREE_LEVEL_TREE)


def test_masked_options_are_never_sampled_and_their_logits_get_no_gradient():
    torch.manual_seed(0)
    policy = HybridActorCritic(TREE, 5, HPPOConfig())
    actor, rng = policy.actor(), np.random.default_rng(0)
    obs = rng.standard_normal((4000, 5)).astype(np.float32)
    masks = np.ones((4000, policy.layout.n_mask), dtype=bool)
    root = policy.layout.mask_slices["action"]
    masks[:2000, root.start + 1] = False  # "wait" masked in the first half
    masks[2000:, root.start] = False  # "move" masked in the second half
    choice = actor(obs, masks, False, rng)[0][:, 0]
    assert not (choice[:2000] == 1).any() and not (choice[2000:] == 0).any()
    assert (choice[:2000] == 0).any() and (choice[2000:] == 1).any()
    greedy = actor(obs, masks, True, rng)[0][:, 0]
    assert not (greedy[:2000] == 1).any() and not (greedy[2000:] == 0).any()
    # the masked option contributes nothing to the entropy and its logit gets no gradient
    masks = torch.from_numpy(masks)
    logits = policy.heads["action"].logits(policy.encoder(torch.from_numpy(obs[:1]))).detach().requires_grad_(True)
    masked = logits.masked_fill(~masks[:1, root], -1e8)
    log_probs = torch.log_softmax(masked, -1)
    (-(log_probs.exp() * log_probs).sum()).backward()
    assert logits.grad[0, 1] == 0.0 and logits.grad[0, 0] != 0.0


CONDITIONED_TREE = load_tree("""
name: conditioned
conditioning: parent
root:
  kind: discrete
  options:
    a: {kind: continuous, params: {x: [0, 1], y: [-5, 5]}}
    b: {kind: discrete, options: {u: null, v: null, w: null}}
""")


def test_the_numpy_actor_samples_the_distributions_the_torch_policy_evaluates():
    """Actions come from the numpy actor, log-probabilities from torch: the two must describe one policy.
    On one state repeated, the sampled frequencies and moments match the torch distributions (per parent
    choice, as the children are conditioned on it), and the greedy action is their mode."""
    torch.manual_seed(0)
    policy = HybridActorCritic(CONDITIONED_TREE, 3, HPPOConfig(init_log_std=-0.5, hidden_sizes=(64, 64)))
    with torch.no_grad():  # away from uniform and zero-mean (root probabilities 0.23 / 0.77 here)
        for p in policy.parameters():
            p.add_(0.2 * torch.randn_like(p))
    layout, n = policy.layout, 40_000
    obs = np.tile(np.array([[0.3, -0.7, 1.1]], np.float32), (n, 1))
    discrete, continuous = policy.actor()(obs, None, False, np.random.default_rng(1))
    root, b = layout.column[0], layout.column[layout.tree.node_index["b"]]
    x = torch.from_numpy(obs[:1])
    features = policy.encoder(x)
    gaussian = policy.heads["a"].gaussian
    with torch.no_grad():
        root_probs = torch.softmax(policy.heads["action"].logits(features), -1)[0].numpy()
        np.testing.assert_allclose(np.bincount(discrete[:, root], minlength=2) / n, root_probs, atol=0.01)
        for choice in (0, 1):  # each child sees the one-hot of the root's choice
            rows = discrete[:, root] == choice
            conditioned = torch.cat([features, torch.eye(2)[choice : choice + 1]], -1)
            mean = gaussian.mean(conditioned)[0].numpy()
            np.testing.assert_allclose(continuous[rows].mean(0), mean, atol=0.02)  # the two means differ by 0.13
            std = gaussian.log_std(conditioned)[0].exp().numpy()  # a state-dependent std
            np.testing.assert_allclose(continuous[rows].std(0), std, rtol=0.05)
            b_probs = torch.softmax(policy.heads["b"].logits(conditioned), -1)[0].numpy()
            np.testing.assert_allclose(np.bincount(discrete[rows, b], minlength=3) / rows.sum(), b_probs, atol=0.02)
    greedy, greedy_continuous = policy.actor()(obs[:1], None, True, np.random.default_rng(2))
    assert greedy[0, root] == root_probs.argmax() == 1
    assert (greedy_continuous == 0).all()  # "a" is on no row's path: not sampled
    only_a = np.ones((1, layout.n_mask), dtype=bool)
    only_a[0, layout.mask_slices["action"].start + 1] = False  # the root must choose "a"
    greedy, greedy_continuous = policy.actor()(obs[:1], only_a, True, np.random.default_rng(2))
    conditioned = torch.cat([features, torch.eye(2)[0:1]], -1)
    with torch.no_grad():
        np.testing.assert_allclose(greedy_continuous[0], gaussian.mean(conditioned)[0].numpy(), rtol=1e-5)


def _sampled_batch(policy, n, shift=0.0):
    """A batch of ``n`` random states with actions from the actor and old log-probs ``shift`` below the truth."""
    obs = np.random.default_rng(0).standard_normal((n, policy.encoder.layers[0].in_features)).astype(np.float32)
    discrete, continuous = policy.actor()(obs, None, False, np.random.default_rng(1))
    obs, discrete, continuous = map(torch.from_numpy, (obs, discrete, continuous))
    with torch.no_grad():
        out = policy(obs, None, discrete, continuous)
    return hppo.Batch(obs=obs, masks=None, discrete=discrete, continuous=continuous, log_prob=out.log_prob - shift,
                      values=out.value, advantages=torch.randn(n), returns=torch.randn(n),
                      valid=torch.ones(n, dtype=torch.bool))  # fmt: skip


def test_per_node_and_joint_ratio_agree_on_a_one_node_tree():
    tree = load_tree("name: one\nroot: {kind: discrete, options: {a: null, b: null, c: null}}")
    torch.manual_seed(0)
    policy = HybridActorCritic(tree, 3, HPPOConfig())
    batch = _sampled_batch(policy, 64)
    batch = batch._replace(log_prob=batch.log_prob - 0.3 * torch.rand_like(batch.log_prob))
    ent = torch.zeros(1)
    per_node, _ = hppo.hppo_loss(policy, batch, HPPOConfig(ratio="per_node"), ent)
    joint, _ = hppo.hppo_loss(policy, batch, HPPOConfig(ratio="joint"), ent)
    torch.testing.assert_close(per_node, joint)


def test_per_node_ratio_differs_from_joint_when_nodes_move_apart():
    torch.manual_seed(0)
    policy = HybridActorCritic(TREE, 5, HPPOConfig())
    shift = torch.zeros(len(TREE.nodes))
    shift[1:] = 0.5  # children's old log-probs differ: the joint ratio multiplies them, per-node does not
    batch = _sampled_batch(policy, 256, shift)
    ent = torch.zeros(len(TREE.nodes))
    per_node, diag = hppo.hppo_loss(policy, batch, HPPOConfig(ratio="per_node"), ent)
    joint, _ = hppo.hppo_loss(policy, batch, HPPOConfig(ratio="joint"), ent)
    assert not torch.isclose(per_node, joint)
    assert diag["approx_kl"][0] == 0.0 and diag["approx_kl"][1] > 0.0  # the root's own ratio is 1


@pytest.mark.parametrize("conditioning", ["none", "parent"])
@pytest.mark.parametrize("state_std", [True, False])
def test_wide_sibling_heads_evaluated_as_one_batch_match_their_own_heads(conditioning, state_std):
    """A one-of over many parameterized options evaluates its Gaussian heads as one batched product: every
    active node's log-probability and entropy equal its own head's, and gradients reach each row's head."""
    options = {f"o{i}": {"kind": "continuous", "params": {"f": [-1, 1], "g": [0, 4]}} for i in range(10)}
    tree = load_tree({"name": "wide", "conditioning": conditioning, "root": {"kind": "discrete", "options": {
        **options, "stop": None, "pick": {"kind": "discrete", "options": {"x": None, "y": None}}}}})  # fmt: skip
    torch.manual_seed(0)
    policy = HybridActorCritic(tree, 3, HPPOConfig(state_std=state_std, mean_bound_margin=0.5))
    assert len(policy.groups) == 1 and len(policy.grouped) == 10
    with torch.no_grad():
        for p in policy.parameters():
            p.add_(0.3 * torch.randn_like(p))
    obs = torch.randn(64, 3)
    discrete, continuous = policy.actor()(obs.numpy(), None, False, np.random.default_rng(0))
    discrete, continuous = torch.from_numpy(discrete), torch.from_numpy(continuous)
    out = policy(obs, None, discrete, continuous, excess=True)
    assert (out.excess[out.active] > 0).any()  # some means past their bounds: the excess is compared, not only 0s
    layout = policy.layout
    features = policy.encoder(obs)
    for position, info in enumerate(layout.head_nodes):
        x = features
        if info.conditioned:
            x = torch.cat([features, torch.nn.functional.one_hot(discrete[:, 0], 12).float()], -1)
        if info.kind == "discrete":
            action = discrete[:, layout.column[info.index]]
        else:
            action = continuous[:, layout.slices[info.index]]
        log_prob, entropy = policy.heads[info.name](x, None, action)
        rows = out.active[:, position]
        # float32 sums in another order over the (128-wide) encoding
        torch.testing.assert_close(out.log_prob[rows, position], log_prob[rows], rtol=1e-3, atol=1e-3)
        torch.testing.assert_close(out.entropy[rows, position], entropy[rows])
        if info.kind == "continuous":
            excess = policy.heads[info.name].bound_excess(x)
            torch.testing.assert_close(out.excess[rows, position], excess[rows], rtol=1e-3, atol=1e-3)
    (out.log_prob * out.active).sum().backward()
    chosen = {f"o{i}" for i in discrete[:, 0].tolist() if i < 10}
    for i in range(10):
        grad = policy.heads[f"o{i}"].gaussian.mean.weight.grad
        assert (grad is not None and grad.abs().sum() > 0) == (f"o{i}" in chosen)
