"""PA-DDPG (Hausknecht and Stone 2016): DDPG over the concatenated action scores and parameters.

The actor outputs K option scores and every option's parameters, ``mu(s)`` of size ``K + n_params``, all bounded
to ``[-1, 1]``; the executed option is the argmax of the (allowed) scores, with all parameters sent to the env.
The critic ``Q(s, a)`` rates the whole output vector.

- Critic loss: Huber between ``Q(s, a)`` and ``r + gamma * Q'(s', mu'(s'))`` (target networks; no bootstrap at a
  termination).
- Actor: follows ``dQ/da`` through ``mu``; with ``inverting_gradients`` (the paper's section 4.3.3) the actor's
  outputs are linear, and each component of ``dQ/da`` is scaled by the room left towards the bound it pushes at,
  and inverted past it; otherwise tanh outputs bound them.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from hierac.agent import register_agent
from hierac.baselines.config import PADDPGConfig
from hierac.baselines.core import BaselineAgent, Learner, Network, QNetwork, masked, masked_argmax
from hierac.baselines.loop import make_train
from hierac.baselines.replay import Batch


def invert_gradients(grad: torch.Tensor, value: torch.Tensor, low: float = -1.0, high: float = 1.0) -> torch.Tensor:
    """Hausknecht and Stone (2016), eq. 11: ``grad`` (an ascent direction) scaled by ``(high - value) / (high -
    low)`` where it increases ``value``, by ``(value - low) / (high - low)`` where it decreases it."""
    room = torch.where(grad > 0, high - value, value - low)
    return grad * room / (high - low)


@register_agent
class PADDPGAgent(BaselineAgent):
    """An ``actor`` (option scores, then parameters) and a ``critic`` Q(s, a) over them."""

    algo = "paddpg"
    config_cls = PADDPGConfig
    config: PADDPGConfig

    @property
    def continuous_size(self) -> int:
        return self.n_options + self.n_params

    def build_networks(self) -> nn.ModuleDict:
        # inverting gradients bound linear outputs; without them, tanh does
        tanh = not self.config.inverting_gradients
        actor = Network(self.obs_size, self.continuous_size, self.config, out_gain=0.01, tanh=tanh)
        critic = QNetwork(self.obs_size, self.continuous_size, 1, self.selector(), self.config)
        return nn.ModuleDict({"actor": actor, "critic": critic})

    def greedy(self, obs, masks):
        out = self.networks["actor"](obs).clamp(-1.0, 1.0)  # (B, K + n_params)
        return masked(out[:, : self.n_options], masks).argmax(dim=1), out

    def random_actions(self, masks, n, rng):
        out = rng.uniform(-1.0, 1.0, (n, self.continuous_size)).astype("float32")
        return masked_argmax(out[:, : self.n_options], masks), out

    def to_rows(self, discrete, continuous):
        return discrete[:, None], continuous[:, self.n_options :]


class PADDPGLearner(Learner):
    """DDPG's update, with inverting gradients for the actor."""

    diagnostics = ("q_loss", "q_mean", "actor_loss")
    config: PADDPGConfig

    def learning_rates(self) -> dict[str, float]:
        return {"critic": self.config.learning_rate, "actor": self.config.actor_learning_rate}

    def update(self, batch: Batch) -> dict[str, float]:
        actor, critic = self.agent.networks["actor"], self.agent.networks["critic"]

        # TD target from the target networks
        with torch.no_grad():
            next_action = self.target["actor"](batch.next_obs).clamp(-1.0, 1.0)
            td_target = self.td_target(batch, self.target["critic"](batch.next_obs, next_action).squeeze(1))

        # critic loss on the stored actor output
        q = critic(batch.obs, batch.continuous).squeeze(1)  # (B,)
        q_loss = F.smooth_l1_loss(q, td_target)
        self.optimise(q_loss, "critic")

        # actor: ascend dQ/da, bounded by inverting gradients
        action = actor(batch.obs)  # (B, K + n_params)
        q_actor = critic(batch.obs, action).squeeze(1)
        dq_da = torch.autograd.grad(q_actor.sum(), action)[0]  # (B, K + n_params), no critic weight gradients
        if self.config.inverting_gradients:
            dq_da = invert_gradients(dq_da, action.detach())
        # a surrogate whose gradient w.r.t. the actor's weights is -dq_da . da/dtheta / B
        surrogate = -(action * dq_da).sum(dim=1).mean()
        self.optimise(surrogate, "actor")

        self.sync_targets(critic=self.config.tau, actor=self.config.actor_tau)
        return {"q_loss": q_loss.item(), "q_mean": q.mean().item(), "actor_loss": -q_actor.mean().item()}


train_paddpg = make_train(PADDPGAgent, PADDPGLearner)
