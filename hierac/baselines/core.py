"""What the four baselines share: the agent (networks, epsilon-greedy acting, saving) and the learner's parts.

Every baseline stores one *stored action* per transition, ``(discrete (B,), continuous (B, m))``:

- DQN: the grid action index, ``m = 0``;
- P-DQN / MP-DQN: the root option and every option's parameters, ``m = n_params``;
- PA-DDPG: the executed option (argmax of the scores) and the actor's output, scores then parameters,
  ``m = n_options + n_params``.

An agent turns stored actions into the flat rows of :mod:`hierac.spaces` (``discrete (B, 1)``, ``continuous
(B, n_params)`` normalised, every option's parameters filled) with :meth:`BaselineAgent.to_rows`.
"""

from __future__ import annotations

import copy
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from hierac.agent import BaseAgent
from hierac.baselines.config import BaselineConfig
from hierac.baselines.discretise import two_level_options
from hierac.baselines.replay import Batch
from hierac.errors import NonFiniteError
from hierac.nn import MLP, clip_grad_norm, init_layer
from hierac.tree import ActionTree

# networks ---------------------------------------------------------------------------------------------


class Network(nn.Module):
    """The hidden layers of ``config`` (:class:`hierac.nn.MLP`, orthogonal init) and a linear output layer,
    optionally squashed by tanh into ``[-1, 1]``."""

    def __init__(self, in_dim: int, out_dim: int, config: BaselineConfig, out_gain: float = 1.0, tanh: bool = False):
        super().__init__()
        self.hidden = MLP(in_dim, config.hidden_sizes, config.activation)
        self.out = init_layer(nn.Linear(self.hidden.out_dim, out_dim), out_gain)
        self.tanh = tanh

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = self.out(self.hidden(x))
        return torch.tanh(y) if self.tanh else y


class QNetwork(nn.Module):
    """``Q(s, x)``: one MLP over the state and a vector ``x`` concatenated, ``n_out`` values.

    P-DQN's Q-network (``x`` = all parameters, one value per option) and PA-DDPG's critic (``x`` = scores and
    parameters, one value). ``selector`` (``(n_options, n_params)``, 1 where a parameter belongs to an option)
    is what :class:`~hierac.baselines.pdqn.MultiPassQNetwork` needs; this forward ignores it.
    """

    def __init__(self, obs_size: int, x_size: int, n_out: int, selector: torch.Tensor, config: BaselineConfig):
        super().__init__()
        self.net = Network(obs_size + x_size, n_out, config)
        self.selector: torch.Tensor  # a buffer
        self.register_buffer("selector", selector)

    def forward(self, obs: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([obs, x], dim=-1))  # (B, n_out)


def masked(values: torch.Tensor, masks: torch.Tensor | None) -> torch.Tensor:
    """``values`` with the masked-out entries at -inf, so a max or argmax never picks them."""
    return values if masks is None else values.masked_fill(~masks, -torch.inf)


def masked_argmax(scores: np.ndarray, masks: np.ndarray | None) -> np.ndarray:
    """Row-wise argmax over the allowed entries (numpy)."""
    return (scores if masks is None else np.where(masks, scores, -np.inf)).argmax(axis=1)


# agent ------------------------------------------------------------------------------------------------


class BaselineAgent(BaseAgent):
    """An off-policy baseline's agent on a two-level tree: online networks, observation statistics, config.

    Subclasses set ``algo`` and ``config_cls`` and implement :meth:`build_networks`, :meth:`greedy`,
    :meth:`random_actions`, :meth:`to_rows` and :attr:`continuous_size`.
    """

    config_cls: ClassVar[type[BaselineConfig]]
    needs_params: ClassVar[bool] = True  # whether the algorithm needs continuous parameters in the tree

    def __init__(self, tree: ActionTree, obs_size: int, config: BaselineConfig, codec: str = "oneof"):
        super().__init__(tree, obs_size, config, codec)
        self.option_nodes = two_level_options(tree, self.algo)  # continuous node of each root option
        self.n_options = len(self.option_nodes)
        self.n_params = self.layout.n_continuous
        if self.needs_params and self.n_params == 0:
            raise ValueError(f"{self.algo} needs continuous parameters; tree {tree.name!r} has none: use algo='dqn'")
        self.networks = self.build_networks()

    @property
    def continuous_size(self) -> int:
        """Width ``m`` of the stored continuous action."""
        raise NotImplementedError

    def build_networks(self) -> nn.ModuleDict:
        """The online networks, by name; what is saved."""
        raise NotImplementedError

    def greedy(self, obs: torch.Tensor, masks: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        """Greedy stored actions ``(discrete (B,), continuous (B, m))`` for normalised ``obs``."""
        raise NotImplementedError

    def random_actions(self, masks: np.ndarray | None, n: int, rng: np.random.Generator):
        """``n`` uniformly random stored actions among the allowed options (uniform parameters)."""
        raise NotImplementedError

    def to_rows(self, discrete: np.ndarray, continuous: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Flat codec rows ``(discrete (B, 1), continuous (B, n_params))`` of stored actions."""
        raise NotImplementedError

    def selector(self) -> torch.Tensor:
        """``(n_options, n_params)`` float: 1 where a parameter belongs to an option."""
        out = torch.zeros(self.n_options, self.n_params)
        for option, index in enumerate(self.option_nodes):
            if index is not None:
                out[option, self.layout.slices[index]] = 1.0
        return out

    @torch.no_grad()
    def explore(
        self, obs: np.ndarray, masks: np.ndarray | None, epsilon: float, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """Epsilon-greedy stored actions for normalised ``obs``: each row is random with probability epsilon."""
        greedy = self.greedy(torch.from_numpy(obs), None if masks is None else torch.from_numpy(masks))
        discrete, continuous = greedy[0].numpy(), greedy[1].numpy()
        random = rng.random(len(obs)) < epsilon
        if random.any():
            rand_discrete, rand_continuous = self.random_actions(masks, len(obs), rng)
            discrete = np.where(random, rand_discrete, discrete)
            continuous = np.where(random[:, None], rand_continuous, continuous).astype(np.float32)
        return discrete, continuous

    def _act_rows(self, obs, masks, deterministic, rng):
        """Greedy rows; ``deterministic=False`` acts epsilon-greedily with ``config.epsilon_end``."""
        epsilon = 0.0 if deterministic else self.config.epsilon_end
        return self.to_rows(*self.explore(self.normalize(obs), masks, epsilon, rng))

    def state_dict(self) -> dict[str, Any]:
        return {**super().state_dict(), "networks": self.networks.state_dict()}

    def _load_state(self, state: dict[str, Any]) -> None:
        self.networks.load_state_dict(state["networks"])


# learner ----------------------------------------------------------------------------------------------


class Learner:
    """Optimisers and target networks for one agent; :meth:`update` does one gradient step on a batch.

    Subclasses set ``diagnostics`` (the keys :meth:`update` returns) and implement :meth:`learning_rates` and
    :meth:`update`.
    """

    diagnostics: ClassVar[tuple[str, ...]]

    def __init__(self, agent: BaselineAgent, config: BaselineConfig):
        self.agent = agent
        self.config = config
        self.target = copy.deepcopy(agent.networks).requires_grad_(False)
        self.n_updates = 0
        # parameter lists by network name, made once (module.parameters() walks the module tree every call)
        self._params: dict[str, list[torch.Tensor]] = {
            name: list(net.parameters()) for name, net in agent.networks.items()
        }
        self._target_params: dict[str, list[torch.Tensor]] = {
            name: list(net.parameters()) for name, net in self.target.items()
        }
        self.optimizers = {
            name: torch.optim.Adam(self._params[name], lr=lr, fused=True)  # fused: one kernel for all parameters
            for name, lr in self.learning_rates().items()
        }

    def update(self, batch: Batch) -> dict[str, float]:
        raise NotImplementedError

    def td_target(self, batch: Batch, next_value: torch.Tensor) -> torch.Tensor:
        """``r + gamma * V(s')``, no bootstrap where s' is terminal (a truncated s' bootstraps)."""
        return batch.rewards + self.config.gamma * (1.0 - batch.terminated) * next_value

    def learning_rates(self) -> dict[str, float]:
        """The Adam learning rate of each trained network, by name."""
        raise NotImplementedError

    def optimise(self, loss: torch.Tensor, name: str) -> None:
        """One gradient step of network ``name`` on ``loss`` (no gradients for any other network), with the
        global gradient-norm clip."""
        if not torch.isfinite(loss):
            raise NonFiniteError(f"{self.agent.algo} loss became {loss.item()} at update {self.n_updates}")
        params = self._params[name]
        for param, grad in zip(params, torch.autograd.grad(loss, params)):
            param.grad = grad
        if self.config.max_grad_norm is not None:
            clip_grad_norm(params, self.config.max_grad_norm)
        self.optimizers[name].step()

    @torch.no_grad()
    def sync_targets(self, **taus: float) -> None:
        """Count the update; every ``target_update_interval`` updates, target <- tau * online + (1 - tau) * target
        for each named network."""
        self.n_updates += 1
        if self.n_updates % self.config.target_update_interval:
            return
        for name, tau in taus.items():
            torch._foreach_lerp_(self._target_params[name], self._params[name], tau)
