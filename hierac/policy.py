"""The hybrid actor-critic: one sub-actor head per tree node on a shared state encoder, and one critic V(s)."""

from __future__ import annotations

from typing import NamedTuple

import torch
from torch import nn

from hierac.config import HPPOConfig
from hierac.heads import HEADS, init_layer
from hierac.spaces import Layout
from hierac.tree import ActionTree

_ACTIVATIONS = {"tanh": torch.tanh, "relu": torch.relu}


class PolicyOutput(NamedTuple):
    """Everything one forward pass gives, batch first."""

    discrete: torch.Tensor  # (B, n_discrete_nodes) int64: every discrete node's choice
    continuous: torch.Tensor  # (B, n_continuous_dims): raw samples in the normalised space
    log_prob: torch.Tensor  # (B, n_nodes): each node's own log-probability
    entropy: torch.Tensor | None  # (B, n_nodes); None when not asked for
    active: torch.Tensor  # (B, n_nodes) bool: is the node on the executed path
    value: torch.Tensor  # (B,)


class MLP(nn.Module):
    """Hidden layers only (orthogonal init, gain sqrt 2); the output width is ``sizes[-1]`` (or ``in_dim``).

    The forward calls the functional ops directly instead of one submodule per layer: at rollout batch sizes
    the per-module call overhead is most of the cost (measured with benchmarks/throughput.py --profile).
    """

    def __init__(self, in_dim: int, sizes: tuple[int, ...], activation: str):
        super().__init__()
        self.layers = nn.ModuleList()
        for size in sizes:
            self.layers.append(init_layer(nn.Linear(in_dim, size), 2**0.5))
            in_dim = size
        self.activation = _ACTIVATIONS[activation]
        self.out_dim = in_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self.layers:
            x = self.activation(nn.functional.linear(x, layer.weight, layer.bias))
        return x


class HybridActorCritic(nn.Module):
    """One head per node of ``tree`` (``nn.ModuleDict`` keyed by node name) on a shared encoder, one V(s).

    Every head produces a distribution and a sample for every state in parallel; the executed action is the
    path that the discrete samples select. A node whose ``conditioned`` flag is set also sees the one-hot of
    its parent's choice.
    """

    def __init__(self, tree: ActionTree, obs_dim: int, config: HPPOConfig | None = None):
        super().__init__()
        config = config or HPPOConfig()
        self.tree = tree
        self.layout = Layout(tree)
        self.encoder = MLP(obs_dim, config.hidden_sizes, config.activation)
        enc_dim = self.encoder.out_dim
        self.heads = nn.ModuleDict()
        for info in tree.nodes:
            in_dim = enc_dim + (tree.nodes[info.parent].size if info.conditioned else 0)
            self.heads[info.name] = HEADS[info.kind](info, in_dim, config.init_log_std)
        if config.share_encoder:
            self.critic_trunk = None
            critic_dim = enc_dim
        else:
            sizes = config.critic_hidden_sizes if config.critic_hidden_sizes is not None else config.hidden_sizes
            self.critic_trunk = MLP(obs_dim, sizes, config.activation)
            critic_dim = self.critic_trunk.out_dim
        self.critic_out = init_layer(nn.Linear(critic_dim, 1), 1.0)

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        """V(s), shape (B,)."""
        trunk = self.encoder if self.critic_trunk is None else self.critic_trunk
        return self.critic_out(trunk(obs)).squeeze(-1)

    def forward(
        self,
        obs: torch.Tensor,
        masks: torch.Tensor | None = None,
        discrete: torch.Tensor | None = None,
        continuous: torch.Tensor | None = None,
        deterministic: bool = False,
        entropy: bool = True,
    ) -> PolicyOutput:
        """Sample every node (or take modes, or evaluate the given ``discrete``/``continuous`` actions).

        Args:
            obs: (B, obs_dim) normalised observations.
            masks: (B, n_mask) bool, True where an option may be chosen; None: all allowed.
            discrete, continuous: actions to evaluate (both or neither), as in :class:`PolicyOutput`.
            deterministic: the mode of every head instead of a sample.
            entropy: compute the entropies (rollouts do not need them: ``PolicyOutput.entropy`` is then None).
        """
        layout = self.layout
        features = self.encoder(obs)  # (B, enc_dim)
        batch = obs.shape[0]
        choices: dict[int, torch.Tensor] = {}
        d_out, c_out, log_probs, entropies, actives = [], [], [], [], []
        for info in layout.nodes:
            x = features
            if info.conditioned:
                parent = layout.nodes[info.parent]
                x = torch.cat([features, nn.functional.one_hot(choices[parent.index], parent.size).float()], -1)
            if info.kind == "discrete":
                mask = None if masks is None else masks[:, layout.mask_slices[info.name]]
                given = None if discrete is None else discrete[:, layout.column[info.index]]
            else:
                mask, given = None, None if continuous is None else continuous[:, layout.slices[info.index]]
            action, log_prob, node_entropy = self.heads[info.name](x, mask, given, deterministic, entropy)
            if info.kind == "discrete":
                choices[info.index] = action
                d_out.append(action)
            else:
                c_out.append(action)
            if info.parent is None:
                actives.append(torch.ones(batch, dtype=torch.bool, device=obs.device))
            else:
                actives.append(actives[info.parent] & (choices[info.parent] == info.option))
            log_probs.append(log_prob)
            entropies.append(node_entropy)
        empty = obs.new_zeros((batch, 0))
        return PolicyOutput(
            discrete=torch.stack(d_out, -1) if d_out else empty.long(),
            continuous=torch.cat(c_out, -1) if c_out else empty,
            log_prob=torch.stack(log_probs, -1),
            entropy=torch.stack(entropies, -1) if entropy else None,
            active=torch.stack(actives, -1),
            value=self.value(obs),
        )
