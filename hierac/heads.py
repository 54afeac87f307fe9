"""Sub-actor heads: one class per node kind, looked up in :data:`HEADS` by the node's ``kind``.

A discrete node gets a :class:`CategoricalHead`; a continuous node a :class:`ContinuousHead`, which joins a
:class:`GaussianHead` over its plain parameters and a :class:`VonMisesHead` over its periodic ones.

A head maps the shared encoding of the state to a distribution over its node's choice. Its torch
``forward`` evaluates given actions (``(log_prob, entropy)``, each with a leading batch dimension) for the
loss; its ``sampler`` chooses actions in numpy, on views of the same weights, for rollouts and acting: at
rollout batch sizes torch's per-op overhead is most of the cost (``python benchmarks/micro.py`` times
the numpy actor against the torch forward at batch 8). Heads know nothing of PPO.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numpy as np
import torch
from torch import nn

from hierac.config import HPPOConfig
from hierac.nn import init_layer, numpy_view
from hierac.tree import ContinuousNode, NodeInfo

MASKED_LOGIT = -1e8  # logit of a masked option: probability exactly 0 in float32, so no entropy either
_LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)
_LOG_2PI_OVER_PI = math.log(2.0)  # von Mises normaliser 2*pi, less the log-Jacobian of theta = pi * a

# (x (B, in_dim) float32, mask (B, k) bool or None, deterministic, rng) -> the chosen actions, batch first
Sampler = Callable[[np.ndarray, "np.ndarray | None", bool, np.random.Generator], np.ndarray]
# (batch, deterministic, rng) -> None: draws from rng what sampling ``batch`` rows would, and computes nothing
Idler = Callable[[int, bool, np.random.Generator], None]


class Head(nn.Module):
    """Interface of a sub-actor head. A node's head (one of :data:`HEADS`) is built as ``cls(info, in_dim,
    config)``: the node, the width of its input (the shared encoding, plus the parent's one-hot if conditioned)
    and the :class:`HPPOConfig`."""

    def forward(
        self, x: torch.Tensor, mask: torch.Tensor | None, action: torch.Tensor, entropy: bool = True
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """``(log_prob, entropy)`` of the given ``action``; the entropy is None unless asked for."""
        raise NotImplementedError

    def sampler(self) -> Sampler:
        """A numpy function that samples actions (or takes the mode if ``deterministic``) from the head's
        current distribution, on views of its weights."""
        raise NotImplementedError

    def idler(self) -> Idler | None:
        """For a head on no row's executed path: a function that draws what its sampler would and computes
        nothing, so a seeded run is the same whether the head is skipped or not; None where the number of
        draws depends on the distribution (the head is then sampled anyway)."""
        return None


class CategoricalHead(Head):
    """Categorical over the node's options; masked options get logit -1e8."""

    def __init__(self, info: NodeInfo, in_dim: int, config: HPPOConfig):
        super().__init__()
        self.logits = init_layer(nn.Linear(in_dim, info.size), 0.01)

    def forward(self, x, mask, action, entropy=True):
        logits = self.logits(x)  # (B, k)
        if mask is not None:
            logits = logits.masked_fill(~mask, MASKED_LOGIT)
        log_probs = torch.log_softmax(logits, dim=-1)
        log_prob = log_probs.gather(-1, action.unsqueeze(-1)).squeeze(-1)
        return log_prob, -(log_probs.exp() * log_probs).sum(dim=-1) if entropy else None

    def option_probs(self, x: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
        """(B, k): each option's probability, 0 where masked."""
        logits = self.logits(x)
        return torch.softmax(logits if mask is None else logits.masked_fill(~mask, MASKED_LOGIT), dim=-1)

    def sampler(self) -> Sampler:
        weight, bias = numpy_view(self.logits)

        def sample(x, mask, deterministic, rng):
            logits = x @ weight + bias
            if mask is not None:
                logits = np.where(mask, logits, -np.inf)  # a masked option can never win the argmax
            if not deterministic:  # Gumbel-max: argmax(logits + Gumbel noise) samples softmax(logits)
                logits = logits + rng.gumbel(size=logits.shape)
            return logits.argmax(axis=-1)

        return sample

    def idler(self) -> Idler:
        size = self.logits.out_features

        def idle(batch, deterministic, rng):
            if not deterministic:
                rng.gumbel(size=(batch, size))

        return idle


def gaussian_terms(
    mean: torch.Tensor,
    log_std: torch.Tensor,
    action: torch.Tensor,
    log_std_range: tuple[float, float | None],
    entropy: bool,
) -> tuple[torch.Tensor, torch.Tensor | None]:
    """``(log_prob, entropy)`` of a diagonal Gaussian at ``action``, summed over the last dimension, with the
    log-std clamped into ``log_std_range`` (its floor: exploration never collapses; its cap, if any: the
    samples do not pile up at the bounds)."""
    log_std = log_std.clamp(*log_std_range)
    z = (action - mean) / log_std.exp()
    log_prob = (-0.5 * z.pow(2) - log_std - _LOG_SQRT_2PI).sum(dim=-1)
    return log_prob, (0.5 + _LOG_SQRT_2PI + log_std).expand_as(mean).sum(-1) if entropy else None


def bound_excess(mean: torch.Tensor, std: torch.Tensor, margin: float) -> torch.Tensor:
    """How far a Gaussian's means lie past the bounds (-1 and 1 in the normalised space) by more than ``margin``
    of their stds: the squared distance, summed over the last dimension (0 inside). The std is detached, so
    a penalty on the excess moves the mean and never widens the std to make room."""
    return (mean.abs() - 1.0 - margin * std.detach()).clamp(min=0).pow(2).sum(-1)


class GaussianHead(Head):
    """Diagonal Gaussian over ``size`` parameters in the normalised [-1, 1] space. Its log-std is a learned
    vector (state-independent), or with ``config.state_std`` a linear function of the state; either way it is
    clamped into ``[log(config.min_std), log(config.max_std)]``. The cap matters where both bounds pay (a turn
    of +-180 degrees not marked periodic): a std growing past the range lands the samples on the bounds, which
    wins as a sampled policy while the greedy action, the mean, lies between them."""

    def __init__(self, in_dim: int, size: int, config: HPPOConfig):
        super().__init__()
        self.state_std = config.state_std
        self.log_std_range = (math.log(config.min_std), None if config.max_std is None else math.log(config.max_std))
        self.bound_margin = config.mean_bound_margin
        self.bound_encoder = config.mean_bound_encoder
        self.mean = init_layer(nn.Linear(in_dim, size), 0.01)
        self.log_std: nn.Linear | nn.Parameter  # a Linear if state_std, else a Parameter
        if self.state_std:  # a linear layer: its many weights move the log-std far faster than one parameter
            self.log_std = init_layer(nn.Linear(in_dim, size), 0.01)
            nn.init.constant_(self.log_std.bias, config.init_log_std)
        else:
            self.log_std = nn.Parameter(torch.full((size,), float(config.init_log_std)))

    def cap_(self) -> None:
        """Puts a state-independent log-std that an optimiser step took past the cap back on it: the clamp
        passes no gradient past the cap, so a parameter left there could never come back down. (A layer's
        log-std is clamped per state, and the states below the cap still move its weights.)"""
        if not self.state_std and self.log_std_range[1] is not None:
            with torch.no_grad():
                cast(torch.Tensor, self.log_std).clamp_(max=self.log_std_range[1])

    def _raw_log_std(self, x: torch.Tensor) -> torch.Tensor:
        """(B, m) from the state's Linear, or the (m,) Parameter; not yet clamped."""
        return cast(nn.Linear, self.log_std)(x) if self.state_std else cast(torch.Tensor, self.log_std)

    def forward(self, x, mask, action, entropy=True):
        return gaussian_terms(self.mean(x), self._raw_log_std(x), action, self.log_std_range, entropy)

    def bound_excess(self, x: torch.Tensor) -> torch.Tensor:
        """(B,) :func:`bound_excess` of the means, with ``config.mean_bound_margin`` of the std; ``x`` detached
        unless ``config.mean_bound_encoder``, so that a penalty on it moves only the mean layer."""
        std = self._raw_log_std(x).clamp(*self.log_std_range).exp()  # (B, m) or (m,): broadcast over the means
        return bound_excess(self.mean(x if self.bound_encoder else x.detach()), std, self.bound_margin)

    def sampler(self) -> Sampler:
        weight, bias = numpy_view(self.mean)
        if self.state_std:
            s_weight, s_bias = numpy_view(cast(nn.Linear, self.log_std))
        else:
            log_std = cast(torch.Tensor, self.log_std).detach().numpy()  # a view: it follows the optimiser's steps

        def sample(x, mask, deterministic, rng):
            mean = x @ weight + bias
            if deterministic:
                return mean
            raw = x @ s_weight + s_bias if self.state_std else log_std
            return mean + np.exp(np.clip(raw, *self.log_std_range)) * rng.standard_normal(mean.shape, np.float32)

        return sample

    def idler(self) -> Idler:
        size = self.mean.out_features

        def idle(batch, deterministic, rng):
            if not deterministic:
                rng.standard_normal((batch, size), np.float32)

        return idle


class VonMisesHead(Head):
    """Von Mises over ``size`` angles, each a normalised value a in [-1, 1] for theta = pi * a (a parameter the
    tree marks ``periodic``: its ``[low, high]`` is one full turn).

    The network outputs the natural parameters v = kappa * (cos mu, sin mu), so the mean direction mu has no
    seam at +-pi (a Gaussian mean must jump from 1 to -1 somewhere as the best angle turns round, and its greedy
    action is wrong near the jump); the concentration kappa = |v| depends on the state and starts near 0
    (uniform).
    """

    def __init__(self, in_dim: int, size: int):
        super().__init__()
        self.size = size
        self.direction = init_layer(nn.Linear(in_dim, 2 * size), 0.01)

    def forward(self, x, mask, action, entropy=True):
        v = self.direction(x).view(x.shape[0], self.size, 2)
        kappa = (v.pow(2).sum(-1) + 1e-12).sqrt()
        log_norm = torch.log(torch.special.i0e(kappa)) + kappa + _LOG_2PI_OVER_PI  # density over a = theta/pi
        theta = math.pi * action
        log_prob = (v[..., 0] * theta.cos() + v[..., 1] * theta.sin() - log_norm).sum(-1)
        if not entropy:
            return log_prob, None
        return log_prob, (log_norm - kappa * torch.special.i1e(kappa) / torch.special.i0e(kappa)).sum(-1)

    def sampler(self) -> Sampler:
        weight, bias = numpy_view(self.direction)

        def sample(x, mask, deterministic, rng):
            v = (x @ weight + bias).reshape(x.shape[0], self.size, 2)
            mu = np.arctan2(v[..., 1], v[..., 0])
            theta = mu if deterministic else rng.vonmises(mu, np.hypot(v[..., 0], v[..., 1]))
            return theta / np.pi

        return sample


class ContinuousHead(Head):
    """A continuous node's head: a :class:`GaussianHead` over its plain parameters and a :class:`VonMisesHead`
    over its periodic ones (either may be absent), independent, each on its own columns of the action."""

    def __init__(self, info: NodeInfo, in_dim: int, config: HPPOConfig):
        super().__init__()
        node = cast(ContinuousNode, info.node)  # HEADS gives this head to continuous nodes only
        names = list(node.params)
        self.size = info.size
        self.linear = [i for i, name in enumerate(names) if name not in node.periodic]
        self.periodic = [i for i, name in enumerate(names) if name in node.periodic]
        self.gaussian = GaussianHead(in_dim, len(self.linear), config) if self.linear else None
        self.von_mises = VonMisesHead(in_dim, len(self.periodic)) if self.periodic else None

    def bound_excess(self, x: torch.Tensor) -> torch.Tensor:
        """(B,) :func:`bound_excess` of the Gaussian part's means (0 with none: a von Mises has no bounds)."""
        return x.new_zeros(x.shape[0]) if self.gaussian is None else self.gaussian.bound_excess(x)

    def _parts(self) -> list[tuple[list[int], Head]]:
        parts = ((self.linear, self.gaussian), (self.periodic, self.von_mises))
        return [(columns, head) for columns, head in parts if head is not None]

    def forward(self, x, mask, action, entropy=True):
        log_prob, ent = 0.0, 0.0  # a node has at least one parameter, so at least one part makes them tensors
        for columns, head in self._parts():
            part_log_prob, part_entropy = head(x, None, action[:, columns], entropy)
            log_prob = log_prob + part_log_prob
            ent = ent + part_entropy if entropy else None
        return log_prob, ent

    def sampler(self) -> Sampler:
        samplers = [(columns, head.sampler()) for columns, head in self._parts()]

        def sample(x, mask, deterministic, rng):
            out = np.empty((x.shape[0], self.size), dtype=np.float32)
            for columns, part in samplers:  # the plain parameters first: the order of the draws from rng
                out[:, columns] = part(x, None, deterministic, rng)
            return out

        return sample

    def idler(self) -> Idler | None:
        # a von Mises sample's draws depend on its concentration
        return None if self.von_mises is not None or self.gaussian is None else self.gaussian.idler()


HEADS: dict[str, type[Head]] = {"discrete": CategoricalHead, "continuous": ContinuousHead}
