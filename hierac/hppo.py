"""H-PPO (Fan et al. 2019): PPO in which every node of the action tree is updated as its own policy.

For node n, ``ratio_n = exp(logp_n - logp_n_old)`` and the clipped surrogate
``min(ratio_n * A, clip(ratio_n, 1 - eps, 1 + eps) * A)`` is summed over the steps where n was on the executed
path and divided by the batch size; in the two-level case these are the paper's r^d and r^c objectives.
``loss = -sum_n surrogate_n + c_v * value_loss - sum_n c_e(n) * entropy_n + sum_d p / 2 * dist(h_d, [lo, hi])^2``:
the last term pulls each discrete node d's mean normalised entropy ``h_d`` (its entropy over the log of the
number of options open, so 1 is uniform for any number of options) toward the target of the schedule
``target_entropy``, or with ``entropy_ceiling`` into the band from that target (the floor ``lo``) to the
ceiling ``hi``; without a ceiling ``lo = hi``. With ``pull_measure: least_option``, ``h_d`` is instead the mean
of k times the least likely open option's probability (k options open; 1 for uniform too), so that a floor
keeps every option tried rather than only the entropy up; with ``least_option_log``, the default, it is the
mean of ``log k / -log p_min``, the same least option on the entropy's log scale, so that a floor holds a node
of many options (a flat tree of 2^n actions) less uniform than one of few; with ``least_used_log`` it is one
number per node and minibatch, ``log K / -log s`` for the share s of the node's steps on which its least used
option would be chosen (:func:`least_used_log`), so that a node sharp in every state but using every option
somewhere is not pulled; ``least_used_gated`` measures that use too, but where it is under the floor measures
the least used option in each state, so that the pull lifts it everywhere. A fixed weight on the raw entropy
means different things for nodes of 2 and of 20 options and at different points of training; the target says
how random each discrete choice should be. The defaults make it a stiff floor alone on the least option, from
0.8 down to 0 by half the run: every option is tried until the task takes off; from there an entropy penalty
(``late_ent_coef`` -0.02 from ``ent_stop_frac`` 0.5) sharpens the policy into the greedy one an agent is judged
by. A floor on the entropy instead can be met by mixing two options while a third, the one the task needs at
its end, is never tried (``results/tuning.md``, "Why Moving does not take off").

The loss may also have ``c * sum_g excess_g`` (``mean_bound_coef`` c, 0 by default), ``excess_g`` the squared
distance by which Gaussian node g's means lie past their bounds beyond ``mean_bound_margin`` (1) of their stds,
summed over g's active steps and divided by the batch size as the surrogate: the codec clips every sample of a
mean past a bound onto the bound, so those samples all do the same and carry no gradient back inside, and the
mean would drift on. The margin leaves a mean free to sit just past a bound that is the task's best value, with
a sixth of its samples still inside. The penalty moves each head's mean layer, not the shared encoder
(``mean_bound_encoder``), so it does not reach the choices of the discrete heads that read the encoder too.
"""

from __future__ import annotations

from typing import NamedTuple, cast

import numpy as np
import torch

from hierac.config import HPPOConfig
from hierac.errors import NonFiniteError
from hierac.nn import clip_grad_norm
from hierac.policy import HybridActorCritic


class Batch(NamedTuple):
    """One rollout, flattened to (B, ...) with B = n_steps * n_envs."""

    obs: torch.Tensor  # (B, obs_dim) normalised, as the policy saw them
    masks: torch.Tensor | None  # (B, n_mask) bool, the masks in force when the action was chosen
    discrete: torch.Tensor  # (B, n_discrete) int64
    continuous: torch.Tensor  # (B, n_continuous) raw samples
    log_prob: torch.Tensor  # (B, n_heads) at collection
    values: torch.Tensor  # (B,) at collection
    advantages: torch.Tensor  # (B,)
    returns: torch.Tensor  # (B,)
    valid: torch.Tensor  # (B,) bool: False for the reset step a NEXT_STEP vector env inserts

    def select(self, index: torch.Tensor | slice) -> Batch:
        return Batch._make(None if t is None else t[index] for t in self)


def compute_gae(
    rewards: np.ndarray,
    values: np.ndarray,
    next_values: np.ndarray,
    terminated: np.ndarray,
    done: np.ndarray,
    gamma: float,
    gae_lambda: float,
) -> tuple[np.ndarray, np.ndarray]:
    """GAE(lambda) over a (T, N) rollout; returns ``(advantages, returns)``.

    Args:
        rewards, values: (T, N) r_t and V(s_t).
        next_values: (T, N) V of the true next state of each transition (the final observation where an
            episode was truncated), so a time limit bootstraps while a termination does not.
        terminated: (T, N) the episode reached a terminal state: no bootstrap.
        done: (T, N) the episode ended (terminated or truncated): the advantage chain is cut.
    """
    deltas = (rewards + gamma * next_values * (1.0 - terminated) - values).astype(np.float32)  # TD errors
    decay = (gamma * gae_lambda * (1.0 - done)).astype(np.float32)  # 0 where the episode ended
    advantages = np.zeros_like(deltas)
    last = np.zeros(rewards.shape[1], dtype=np.float32)
    for t in reversed(range(rewards.shape[0])):  # A_t = delta_t + gamma * lambda * A_{t+1}
        last = deltas[t] + decay[t] * last
        advantages[t] = last
    return advantages, advantages + values


def open_log_sizes(policy: HybridActorCritic, masks: torch.Tensor | None) -> torch.Tensor:
    """(B, n_heads): for each discrete node the log of the number of options open at each step (the maximum
    of its entropy there), 0 for continuous nodes."""
    layout = policy.layout
    batch = 1 if masks is None else masks.shape[0]
    columns = []
    for info in layout.head_nodes:
        if info.kind != "discrete":
            columns.append(torch.zeros(batch))
        elif masks is None:
            columns.append(torch.full((batch,), float(np.log(info.size))))
        else:
            columns.append(masks[:, layout.mask_slices[info.name]].sum(-1).clamp(min=1).float().log())
    return torch.stack(columns, -1)


def least_options(
    policy: HybridActorCritic, option_probs: tuple[torch.Tensor | None, ...], masks: torch.Tensor | None, batch: int
) -> torch.Tensor:
    """(batch, n_heads): for each discrete node its least likely open option's probability times the number of
    open options (1 for uniform), 0 for the other nodes and for a node on no step's path (its probs None)."""
    columns = []
    for info, probs in zip(policy.layout.head_nodes, option_probs, strict=True):
        if probs is None:
            columns.append(torch.zeros(batch))
        elif masks is None:
            columns.append(probs.min(dim=-1).values * probs.shape[-1])
        else:
            mask = masks[:, policy.layout.mask_slices[info.name]]
            columns.append(probs.masked_fill(~mask, 1.0).min(dim=-1).values * mask.sum(-1))
    return torch.stack(columns, -1)


def least_used_log(
    policy: HybridActorCritic,
    option_probs: tuple[torch.Tensor | None, ...],
    masks: torch.Tensor | None,
    choosing: torch.Tensor,
    gate: float | None = None,
) -> torch.Tensor:
    """(n_heads,): for each discrete node ``log K / -log s``, s the share of its steps on which the least used
    option would be chosen (each option's probability averaged over the ``choosing`` steps where it is open), K
    the options open on any of them; 0 for the other nodes. A node that chooses each option with certainty in
    states of its own scores as high as a uniform one: what it measures is use over the states, not randomness
    in each.

    With ``gate`` (a floor), a node whose measure is under it scores instead the mean over those steps of
    ``log k / -log p`` for that option (at most 1), k the options open at the step and p its probability there:
    the pull then lifts the unused option in every state, where the share's gradient would lift it mostly in
    the states that already choose it."""
    measures = []
    for column, (info, probs) in enumerate(zip(policy.layout.head_nodes, option_probs, strict=True)):
        if probs is None:
            measures.append(choosing.new_zeros(()))
            continue
        weight = choosing[:, column].unsqueeze(-1)  # (B, 1)
        opened = weight.expand_as(probs) if masks is None else masks[:, policy.layout.mask_slices[info.name]] * weight
        steps = opened.sum(0)  # (k,) steps on which each option was open
        share = (probs * weight).sum(0) / steps.clamp(min=1)
        open_any = steps > 0
        least = share.masked_fill(~open_any, 2.0).argmin()  # a share is at most 1: a closed option is never least
        log_size = open_any.sum().clamp(min=1).float().log()
        measure = log_size / (-share[least].clamp(min=1e-30).log()).clamp(min=1e-8)
        if gate is not None and measure < gate:
            on = opened[:, least]  # (B,) the steps that could have chosen it
            log_k = open_log_sizes(policy, masks)[:, column]
            # capped at 1 (uniform), so the states where the option is already likelier than 1/k do not count more
            surprisal = torch.maximum(-probs[:, least].clamp(min=1e-30).log(), log_k)
            state = log_k / surprisal.clamp(min=1e-8)
            measure = (state * on).sum() / on.sum().clamp(min=1)
        measures.append(measure)
    return torch.stack(measures)


def hppo_loss(
    policy: HybridActorCritic,
    mb: Batch,
    config: HPPOConfig,
    ent_coefs: torch.Tensor,
    band: tuple[float, float] | None = None,
) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """The H-PPO loss of one minibatch and its diagnostics (per-node tensors of shape (n_heads,)); ``band`` is
    the (floor, ceiling) of ``pull_measure`` the discrete nodes are pulled into (None: no pull)."""
    least_option = config.pull_measure != "entropy"
    out = policy(mb.obs, mb.masks, mb.discrete, mb.continuous, option_probs=least_option,
                 excess=config.mean_bound_coef > 0)  # fmt: skip
    active = out.active & mb.valid.unsqueeze(-1)  # (B, n_heads)
    weight = active.float()
    n = mb.valid.sum().clamp(min=1)
    # inactive nodes never enter a ratio: their log-ratio is 0 and carries no gradient
    logratio = torch.where(active, out.log_prob - mb.log_prob, torch.zeros_like(out.log_prob))
    advantages = mb.advantages
    if config.norm_adv:  # per-minibatch advantage normalisation (PPO details #7), over valid steps
        valid = mb.valid.float()
        mean = (advantages * valid).sum() / n
        std = (((advantages - mean) * valid).pow(2).sum() / n).sqrt()
        advantages = (advantages - mean) / (std + 1e-8)
    eps = config.clip_coef

    # policy loss
    if config.ratio == "per_node":
        ratio = logratio.exp()  # (B, n_heads)
        adv = advantages.unsqueeze(-1)
        pg_losses = torch.max(-adv * ratio, -adv * ratio.clamp(1 - eps, 1 + eps))
        pg_loss = ((pg_losses * weight).sum(0) / n).sum()
    else:  # ablation: one ratio of the summed log-probs of the active nodes
        joint_ratio = logratio.sum(-1).exp()
        pg_losses = torch.max(-advantages * joint_ratio, -advantages * joint_ratio.clamp(1 - eps, 1 + eps))
        pg_loss = (pg_losses * mb.valid).sum() / n
        ratio = logratio.exp()

    # value loss
    v_loss_unclipped = (out.value - mb.returns).pow(2)
    if config.clip_vloss:
        v_clipped = mb.values + (out.value - mb.values).clamp(-eps, eps)
        v_loss_unclipped = torch.max(v_loss_unclipped, (v_clipped - mb.returns).pow(2))
    v_loss = 0.5 * (v_loss_unclipped * mb.valid).sum() / n

    # entropy bonus, per node summed over its active steps and divided by the batch size, as the surrogate
    entropy_sum = (out.entropy * weight).sum(0)  # (n_heads,)
    loss = pg_loss - (ent_coefs * (entropy_sum / n)).sum() + config.vf_coef * v_loss
    if out.excess is not None:
        loss = loss + config.mean_bound_coef * (out.excess * weight).sum() / n

    # entropy pull, per discrete node over its active steps with a choice (two or more options open)
    log_size = open_log_sizes(policy, mb.masks)
    choosing = weight * (log_size > 0)
    n_choosing = choosing.sum(0)
    norm_entropy = (out.entropy / log_size.clamp(min=1e-8) * choosing).sum(0) / n_choosing.clamp(min=1)
    measure = norm_entropy
    if out.option_probs is not None and config.pull_measure in ("least_option", "least_option_log"):
        least = least_options(policy, out.option_probs, mb.masks, mb.obs.shape[0])  # k p_min
        if config.pull_measure == "least_option_log":  # log k / -log p_min, on the normalised entropy's log scale
            least = log_size / (log_size - least.clamp(min=1e-30).log()).clamp(min=1e-8)
        measure = (least * choosing).sum(0) / n_choosing.clamp(min=1)
    elif out.option_probs is not None:  # least_used_log, least_used_gated
        gate = band[0] if band is not None and config.pull_measure == "least_used_gated" else None
        measure = least_used_log(policy, out.option_probs, mb.masks, choosing, gate)
    if band is not None:
        pulled = n_choosing > 0
        floor, ceiling = band
        distance = (measure - ceiling).clamp(min=0) + (measure - floor).clamp(max=0)
        loss = loss + config.entropy_pull / 2 * distance.pow(2)[pulled].sum()

    with torch.no_grad():
        n_active = weight.sum(0).clamp(min=1)
        deviation = ratio - 1  # 0 for inactive nodes (their log-ratio is 0)
        diagnostics = {
            "pg_loss": pg_loss.detach(),
            "v_loss": v_loss.detach(),
            "loss": loss.detach(),
            "entropy": entropy_sum.detach() / n_active,  # the node's own, over its active steps
            "norm_entropy": norm_entropy.detach(),  # 0 for continuous nodes
            **({"least_option": measure.detach()} if least_option else {}),
            "approx_kl": (deviation - logratio).sum(0) / n_active,  # (n_heads,)
            "clipfrac": (deviation.abs() > eps).sum(0) / n_active,
            "ratio_max_dev": deviation.abs().max(),
        }
    return loss, diagnostics


def entropy_weights(config: HPPOConfig, node_names: list[str], progress: float = 0.0) -> torch.Tensor:
    """Each node's entropy weight after ``progress`` (a fraction) of training: ``ent_coef``, annealed
    linearly to 0 with ``anneal_ent``, then ``late_ent_coef`` from ``ent_stop_frac`` on."""
    late = progress >= config.ent_stop_frac
    weights = config.late_ent_coef if late else config.ent_coef
    scale = 1.0 - progress if config.anneal_ent and not late else 1.0
    if isinstance(weights, dict):
        return scale * torch.tensor([weights.get(name, 0.0) for name in node_names])
    return scale * torch.full((len(node_names),), weights)


def entropy_band(config: HPPOConfig, progress: float = 0.0) -> tuple[float, float] | None:
    """The (floor, ceiling) of ``pull_measure`` the discrete nodes are pulled into after ``progress`` (a
    fraction) of training: each goes linearly from its schedule's first value (``target_entropy``,
    ``entropy_ceiling``) at the start to its second at ``target_entropy_until`` (the ceiling: at
    ``entropy_ceiling_until`` where that is set), held there; the ceiling is
    never below the floor, and without one the band is the floor alone."""
    if config.target_entropy is None:
        return None

    def scheduled(start_end: tuple[float, float], until: float) -> float:
        return start_end[0] + (start_end[1] - start_end[0]) * min(1.0, progress / until)

    floor = scheduled(config.target_entropy, config.target_entropy_until)
    if config.entropy_ceiling is None:
        return floor, floor
    ceiling_until = config.entropy_ceiling_until or config.target_entropy_until
    return floor, max(floor, scheduled(config.entropy_ceiling, ceiling_until))


def update(
    policy: HybridActorCritic,
    optimizer: torch.optim.Optimizer,
    batch: Batch,
    config: HPPOConfig,
    progress: float = 0.0,
) -> dict[str, float]:
    """Epochs of minibatch updates over one rollout, ``progress`` (a fraction) into training, which sets the
    entropy weights (:func:`entropy_weights`) and band (:func:`entropy_band`). Returns diagnostics averaged
    over minibatches, per node under ``approx_kl/<node>``, ``clipfrac/<node>``, ``entropy/<node>`` (its mean
    entropy over the steps it was active, not the loss term's share of the batch), ``norm_entropy/<node>``,
    ``ent_coef/<node>``, and ``entropy_target`` and ``entropy_ceiling`` (the band's floor and ceiling; NaN: no
    pull), plus the first minibatch's ``first_ratio_max_dev`` (0 up to rounding: a buffer or log-prob bug shows
    here)."""
    names = [info.name for info in policy.tree.head_nodes]
    ent_coefs = entropy_weights(config, names, progress)
    band = entropy_band(config, progress)
    params = list(policy.parameters())
    sums: dict[str, torch.Tensor] = {}
    n_updates = 0
    first_dev = None
    for _epoch in range(config.n_epochs):
        # one shuffled copy per epoch, cut into contiguous minibatches (views: no gather per minibatch)
        shuffled = batch.select(torch.randperm(batch.obs.shape[0]))
        bounds = np.linspace(0, batch.obs.shape[0], config.n_minibatches + 1).astype(int)
        for start, stop in zip(bounds[:-1], bounds[1:]):
            loss, diag = hppo_loss(policy, shuffled.select(slice(start, stop)), config, ent_coefs, band)
            if not torch.isfinite(loss):
                raise NonFiniteError(
                    f"the H-PPO loss is not finite (pg_loss {diag['pg_loss']:.4g}, v_loss {diag['v_loss']:.4g}); "
                    "no step was taken. Check the rewards' scale, or lower the learning rate"
                )
            if first_dev is None:
                first_dev = float(diag["ratio_max_dev"])
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            clip_grad_norm(params, config.max_grad_norm)
            optimizer.step()
            policy.cap_std_()
            for key, value in diag.items():
                sums[key] = sums.get(key, 0) + value
            n_updates += 1
        if config.target_kl is not None and float(diag["approx_kl"].max()) > config.target_kl:
            break

    means = {key: value / n_updates for key, value in sums.items()}
    means["ent_coef"] = ent_coefs
    out: dict[str, float] = {
        "first_ratio_max_dev": cast(float, first_dev),  # set by the first minibatch
        "updates": float(n_updates),
        "entropy_target": float("nan") if band is None else band[0],
        "entropy_ceiling": float("nan") if band is None else band[1],
    }
    for key, value in means.items():
        if value.ndim == 0:
            out[key] = float(value)
        else:
            for name, v in zip(names, value.tolist()):
                out[f"{key}/{name}"] = v
    valid = batch.valid
    y, pred = batch.returns[valid], batch.values[valid]
    var_y = float(y.var())
    out["explained_variance"] = float("nan") if var_y == 0 else 1.0 - float((y - pred).var()) / var_y
    return out
