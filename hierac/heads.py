"""Sub-actor heads: one class per node kind, looked up in :data:`HEADS` by the node's ``kind``.

A head maps the shared encoding of the state to a distribution over its node's choice. Its torch
``forward`` evaluates given actions (``(log_prob, entropy)``, each with a leading batch dimension) for the
loss; its ``sampler`` chooses actions in numpy, on views of the same weights, for rollouts and acting: at
rollout batch sizes torch's per-op overhead is most of the cost (``python benchmarks/micro.py``: 50 us for
the numpy actor of the CartPole policy at batch 8, 303 us for its torch forward). Heads know nothing of PPO.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar

import numpy as np
import torch
from torch import nn

from hierac.config import HPPOConfig
from hierac.nn import init_layer, numpy_view
from hierac.tree import NodeInfo

MASKED_LOGIT = -1e8  # logit of a masked option: probability exactly 0 in float32, so no entropy either
_LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)
_LOG_2PI_OVER_PI = math.log(2.0)  # von Mises normaliser 2*pi, less the log-Jacobian of theta = pi * a

# (x (B, in_dim) float32, mask (B, k) bool or None, deterministic, rng) -> the chosen actions, batch first
Sampler = Callable[[np.ndarray, "np.ndarray | None", bool, np.random.Generator], np.ndarray]


class Head(nn.Module):
    """Interface of a sub-actor head, built as ``cls(info, in_dim, config)``: the node, the width of its input
    (the shared encoding, plus the parent's one-hot if conditioned) and the :class:`HPPOConfig`."""

    kind: ClassVar[str]

    def forward(
        self, x: torch.Tensor, mask: torch.Tensor | None, action: torch.Tensor, entropy: bool = True
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """``(log_prob, entropy)`` of the given ``action``; the entropy is None unless asked for."""
        raise NotImplementedError

    def sampler(self) -> Sampler:
        """A numpy function that samples actions (or takes the mode if ``deterministic``) from the head's
        current distribution, on views of its weights."""
        raise NotImplementedError


HEADS: dict[str, type[Head]] = {}


def register_head(kind: str) -> Callable[[type[Head]], type[Head]]:
    """Class decorator: the head class for nodes of ``kind``."""

    def register(cls: type[Head]) -> type[Head]:
        cls.kind = kind
        HEADS[kind] = cls
        return cls

    return register


@register_head("discrete")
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


@register_head("continuous")
class GaussianHead(Head):
    """Diagonal Gaussian in the normalised [-1, 1] space, with a state-independent learned log-std.

    A parameter the tree marks ``periodic`` (an angle whose ``[low, high]`` is one full turn) follows a von
    Mises distribution instead, over theta = pi * a for its normalised value a. The network outputs its
    natural parameters v = kappa * (cos mu, sin mu), so the mean direction mu has no seam at +-pi (a Gaussian
    mean must jump from 1 to -1 somewhere as the best angle turns round, and its greedy action is wrong near
    the jump); the concentration kappa = |v| depends on the state and starts near 0 (uniform).
    """

    def __init__(self, info: NodeInfo, in_dim: int, config: HPPOConfig):
        super().__init__()
        self.min_log_std, self.state_std = math.log(config.min_std), config.state_std
        names = list(info.node.params)
        periodic = [i for i, name in enumerate(names) if name in info.node.periodic]
        linear = [i for i, name in enumerate(names) if name not in info.node.periodic]
        self.size, self.linear, self.periodic = info.size, linear, periodic
        if linear:
            self.mean = init_layer(nn.Linear(in_dim, len(linear)), 0.01)
            if self.state_std:  # a linear layer: its many weights move the log-std far faster than one parameter
                self.log_std = init_layer(nn.Linear(in_dim, len(linear)), 0.01)
                nn.init.constant_(self.log_std.bias, config.init_log_std)
            else:
                self.log_std = nn.Parameter(torch.full((len(linear),), float(config.init_log_std)))
        if periodic:
            self.direction = init_layer(nn.Linear(in_dim, 2 * len(periodic)), 0.01)

    def forward(self, x, mask, action, entropy=True):
        log_prob, ent = 0.0, 0.0  # every node has a parameter, so at least one branch below makes them tensors
        if self.linear:
            mean = self.mean(x)  # (B, m)
            log_std = self.log_std(x) if self.state_std else self.log_std  # (B, m) or (m,)
            log_std = log_std.clamp(min=self.min_log_std)  # the floor: exploration never collapses
            z = (action[:, self.linear] - mean) / log_std.exp()
            log_prob = (-0.5 * z.pow(2) - log_std - _LOG_SQRT_2PI).sum(dim=-1)
            if entropy:
                ent = (0.5 + _LOG_SQRT_2PI + log_std).expand_as(mean).sum(-1)
        if self.periodic:
            v = self.direction(x).view(x.shape[0], len(self.periodic), 2)
            kappa = (v.pow(2).sum(-1) + 1e-12).sqrt()
            log_norm = torch.log(torch.special.i0e(kappa)) + kappa + _LOG_2PI_OVER_PI  # density over a = theta/pi
            theta = math.pi * action[:, self.periodic]
            log_prob = log_prob + (v[..., 0] * theta.cos() + v[..., 1] * theta.sin() - log_norm).sum(-1)
            if entropy:
                ent = ent + (log_norm - kappa * torch.special.i1e(kappa) / torch.special.i0e(kappa)).sum(-1)
        return log_prob, ent if entropy else None

    def sampler(self) -> Sampler:
        linear, periodic = self.linear, self.periodic
        if linear:
            weight, bias = numpy_view(self.mean)
            if self.state_std:
                s_weight, s_bias = numpy_view(self.log_std)
            else:
                log_std = self.log_std.detach().numpy()  # a view: it follows the optimiser's steps
        if periodic:
            d_weight, d_bias = numpy_view(self.direction)

        def sample(x, mask, deterministic, rng):
            out = np.empty((x.shape[0], self.size), dtype=np.float32)
            if linear:
                mean = x @ weight + bias
                raw = x @ s_weight + s_bias if self.state_std else log_std
                std = np.exp(np.maximum(raw, self.min_log_std))
                noise = 0.0 if deterministic else std * rng.standard_normal(mean.shape, np.float32)
                out[:, linear] = mean + noise
            if periodic:
                v = (x @ d_weight + d_bias).reshape(x.shape[0], len(periodic), 2)
                mu = np.arctan2(v[..., 1], v[..., 0])
                theta = mu if deterministic else rng.vonmises(mu, np.hypot(v[..., 0], v[..., 1]))
                out[:, periodic] = theta / np.pi
            return out

        return sample
