"""DQN on the discretised tree (Mnih et al. 2015), with Double DQN targets (van Hasselt et al. 2016).

Each continuous node of the two-level tree becomes a grid (:func:`~hierac.baselines.discretise.discretise`), one
discrete action per (option, grid point); ``Q(s)`` has one output per action. The TD target is
``r + gamma * Q_target(s', argmax_a Q(s', a))`` (no bootstrap at a termination), the loss Huber's, and the target
network a hard copy every ``target_update_interval`` updates.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from hierac.agent import register_agent
from hierac.baselines.config import DQNConfig
from hierac.baselines.core import BaselineAgent, Learner, Network, masked, masked_argmax
from hierac.baselines.discretise import discretise
from hierac.baselines.loop import make_train
from hierac.baselines.replay import Batch
from hierac.tree import ActionTree


@register_agent
class DQNAgent(BaselineAgent):
    """A Q-network over the discretised tree's actions (:attr:`actions`)."""

    algo = "dqn"
    config_cls = DQNConfig
    needs_params = False
    config: DQNConfig

    def __init__(self, tree: ActionTree, obs_size: int, config: DQNConfig, codec: str = "oneof"):
        self.actions = discretise(tree, config.grid_sizes, config.default_grid_size, config.grid_spacing)
        self._action_option = torch.from_numpy(self.actions.option)
        super().__init__(tree, obs_size, config, codec)

    @property
    def continuous_size(self) -> int:
        return 0

    def build_networks(self) -> nn.ModuleDict:
        return nn.ModuleDict({"q": Network(self.obs_size, len(self.actions), self.config)})

    def action_masks(self, masks: torch.Tensor | None) -> torch.Tensor | None:
        """``(B, n_actions)`` from the root's ``(B, n_options)`` masks: an action is allowed with its option."""
        return None if masks is None else masks[:, self._action_option]

    def greedy(self, obs, masks):
        q = masked(self.networks["q"](obs), self.action_masks(masks))  # (B, n_actions)
        return q.argmax(dim=1), torch.zeros(len(obs), 0)

    def random_actions(self, masks, n, rng):
        allowed = None if masks is None else masks[:, self.actions.option]
        return masked_argmax(rng.random((n, len(self.actions))), allowed), np.zeros((n, 0), dtype=np.float32)

    def to_rows(self, discrete, continuous):
        return self.actions.option[discrete][:, None], self.actions.params[discrete]


class DQNLearner(Learner):
    """(Double) DQN's update."""

    diagnostics = ("q_loss", "q_mean")
    agent: DQNAgent
    config: DQNConfig

    def learning_rates(self) -> dict[str, float]:
        return {"q": self.config.learning_rate}

    def update(self, batch: Batch) -> dict[str, float]:
        q_net, q_target = self.agent.networks["q"], self.target["q"]
        next_masks = self.agent.action_masks(batch.next_masks)

        # TD target: the online network picks the next action, the target network rates it (Double DQN)
        with torch.no_grad():
            next_q = masked(q_target(batch.next_obs), next_masks)  # (B, n_actions)
            if self.config.double:
                next_action = masked(q_net(batch.next_obs), next_masks).argmax(dim=1, keepdim=True)
                next_value = next_q.gather(1, next_action).squeeze(1)
            else:
                next_value = next_q.max(dim=1).values
            td_target = self.td_target(batch, next_value)

        # Q loss
        q = q_net(batch.obs).gather(1, batch.discrete[:, None]).squeeze(1)  # (B,)
        q_loss = F.smooth_l1_loss(q, td_target)
        self.optimise(q_loss, "q")
        self.sync_targets(q=self.config.tau)
        return {"q_loss": q_loss.item(), "q_mean": q.mean().item()}


train_dqn = make_train(DQNAgent, DQNLearner)
