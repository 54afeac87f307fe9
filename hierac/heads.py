"""Sub-actor heads: one class per node kind, looked up in :data:`HEADS` by the node's ``kind``.

A head maps the shared encoding of the state to a distribution over its node's choice, and in one call
samples (or takes the mode, or evaluates a given action), returning ``(action, log_prob, entropy)``, each
with a leading batch dimension. Heads know nothing of PPO.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar

import torch
from torch import nn

from hierac.tree import NodeInfo

MASKED_LOGIT = -1e8  # logit of a masked option: probability exactly 0 in float32, so no entropy either
_LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)


def init_layer(layer: nn.Linear, gain: float) -> nn.Linear:
    """Orthogonal weights with the given gain, zero bias (PPO details #2)."""
    nn.init.orthogonal_(layer.weight, gain)
    nn.init.zeros_(layer.bias)
    return layer


class Head(nn.Module):
    """Interface of a sub-actor head."""

    kind: ClassVar[str]

    def forward(
        self,
        x: torch.Tensor,
        mask: torch.Tensor | None = None,
        action: torch.Tensor | None = None,
        deterministic: bool = False,
        entropy: bool = True,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
        """Sample (or the mode if ``deterministic``, or evaluate ``action``): ``(action, log_prob, entropy)``;
        the entropy is None unless asked for."""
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

    def __init__(self, info: NodeInfo, in_dim: int, init_log_std: float = 0.0):
        super().__init__()
        self.logits = init_layer(nn.Linear(in_dim, info.size), 0.01)

    def forward(self, x, mask=None, action=None, deterministic=False, entropy=True):
        logits = self.logits(x)  # (B, k)
        if mask is not None:
            logits = logits.masked_fill(~mask, MASKED_LOGIT)
        log_probs = torch.log_softmax(logits, dim=-1)
        probs = log_probs.exp()  # masked options: exactly 0, so never sampled
        if action is None:
            # exponential race: argmax p_i / E_i with E_i ~ Exp(1) samples i with probability p_i; a masked
            # option (p_i = 0 exactly) never wins. Cheaper than torch.multinomial at small batches (measured).
            race = probs if deterministic else probs / torch.empty_like(probs).exponential_().clamp_(min=1e-20)
            action = race.argmax(dim=-1)
        log_prob = log_probs.gather(-1, action.unsqueeze(-1)).squeeze(-1)
        return action, log_prob, -(probs * log_probs).sum(dim=-1) if entropy else None


@register_head("continuous")
class GaussianHead(Head):
    """Diagonal Gaussian in the normalised [-1, 1] space, with a state-independent learned log-std."""

    def __init__(self, info: NodeInfo, in_dim: int, init_log_std: float = 0.0):
        super().__init__()
        self.mean = init_layer(nn.Linear(in_dim, info.size), 0.01)
        self.log_std = nn.Parameter(torch.full((info.size,), float(init_log_std)))

    def forward(self, x, mask=None, action=None, deterministic=False, entropy=True):
        mean = self.mean(x)  # (B, m)
        std = self.log_std.exp()
        if action is None:
            action = mean if deterministic else mean + std * torch.randn_like(mean)
        z = (action - mean) / std
        log_prob = (-0.5 * z.pow(2) - self.log_std - _LOG_SQRT_2PI).sum(dim=-1)
        if not entropy:
            return action, log_prob, None
        return action, log_prob, (0.5 + _LOG_SQRT_2PI + self.log_std).sum().expand(mean.shape[0])
