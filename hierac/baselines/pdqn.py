"""P-DQN (Xiong et al. 2018) and MP-DQN (Bester et al. 2019).

A parameter network ``x(s)`` gives every option's parameters at once (tanh outputs, the normalised ``[-1, 1]``
space); a Q-network ``Q(s, x)`` gives one value per root option. The executed option is
``argmax_k Q_k(s, x(s))``, with all of ``x(s)`` sent to the env.

- Q loss: Huber between ``Q_k(s, x)`` (the stored option and parameters) and
  ``r + gamma * max_k Q'_k(s', x'(s'))`` with target networks ``Q'`` and ``x'``; no bootstrap at a termination.
- Parameter loss: ``-sum_k Q_k(s, x(s))``, stepped for the parameter network only.

MP-DQN differs only in the Q-network's forward (:class:`MultiPassQNetwork`): pass k sees only option k's
parameters, so Q_k no longer depends on the other options' parameters.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from hierac.agent import register_agent
from hierac.baselines.config import MPDQNConfig, PDQNConfig
from hierac.baselines.core import BaselineAgent, Learner, Network, QNetwork, masked, masked_argmax
from hierac.baselines.loop import make_train
from hierac.baselines.replay import Batch


class MultiPassQNetwork(QNetwork):
    """MP-DQN's Q-network: K passes of one MLP as one (B * K) batch; pass k keeps only option k's parameters
    (the others zeroed), and Q_k is output k of pass k (Bester et al. 2019, section 3)."""

    def forward(self, obs: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        n_options = self.selector.shape[0]
        passes = x[:, None, :] * self.selector  # (B, K, n_params)
        q = self.net(torch.cat([obs[:, None, :].expand(-1, n_options, -1), passes], dim=-1))  # (B, K, K)
        return q.diagonal(dim1=1, dim2=2)  # (B, K): Q_k from pass k


@register_agent
class PDQNAgent(BaselineAgent):
    """A parameter network ``actor`` (x(s)) and a Q-network ``q`` (Q(s, x))."""

    algo = "pdqn"
    config_cls = PDQNConfig
    q_network_cls: type[QNetwork] = QNetwork

    @property
    def continuous_size(self) -> int:
        return self.n_params

    def build_networks(self) -> nn.ModuleDict:
        actor = Network(self.obs_size, self.n_params, self.config, out_gain=0.01, tanh=True)
        q = self.q_network_cls(self.obs_size, self.n_params, self.n_options, self.selector(), self.config)
        return nn.ModuleDict({"actor": actor, "q": q})

    def greedy(self, obs, masks):
        params = self.networks["actor"](obs)  # (B, n_params)
        q = masked(self.networks["q"](obs, params), masks)  # (B, K)
        return q.argmax(dim=1), params

    def random_actions(self, masks, n, rng):
        option = masked_argmax(rng.random((n, self.n_options)), masks)
        return option, rng.uniform(-1.0, 1.0, (n, self.n_params)).astype("float32")

    def to_rows(self, discrete, continuous):
        return discrete[:, None], continuous


@register_agent
class MPDQNAgent(PDQNAgent):
    """P-DQN with the multi-pass Q-network."""

    algo = "mpdqn"
    config_cls = MPDQNConfig
    q_network_cls = MultiPassQNetwork


class PDQNLearner(Learner):
    """P-DQN's (and MP-DQN's) update: a Q step, then a parameter-network step."""

    diagnostics = ("q_loss", "q_mean", "actor_loss")
    config: PDQNConfig

    def learning_rates(self) -> dict[str, float]:
        return {"q": self.config.learning_rate, "actor": self.config.actor_learning_rate}

    def update(self, batch: Batch) -> dict[str, float]:
        actor, q_net = self.agent.networks["actor"], self.agent.networks["q"]

        # TD target from the target networks
        with torch.no_grad():
            next_params = self.target["actor"](batch.next_obs)
            next_q = masked(self.target["q"](batch.next_obs, next_params), batch.next_masks)  # (B, K)
            td_target = self.td_target(batch, next_q.max(dim=1).values)

        # Q loss on the stored option and parameters
        q = q_net(batch.obs, batch.continuous).gather(1, batch.discrete[:, None]).squeeze(1)  # (B,)
        q_loss = F.smooth_l1_loss(q, td_target)
        self.optimise(q_loss, "q")

        # parameter loss: maximise sum_k Q_k(s, x(s)) w.r.t. x only (Xiong et al. 2018, eq. 7)
        actor_loss = -q_net(batch.obs, actor(batch.obs)).sum(dim=1).mean()
        self.optimise(actor_loss, "actor")

        self.sync_targets(q=self.config.tau, actor=self.config.actor_tau)
        return {"q_loss": q_loss.item(), "q_mean": q.mean().item(), "actor_loss": actor_loss.item()}


train_pdqn = make_train(PDQNAgent, PDQNLearner)
train_mpdqn = make_train(MPDQNAgent, PDQNLearner)
