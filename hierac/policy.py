"""The hybrid actor-critic: one sub-actor head per tree node on a shared state encoder, and one critic V(s)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch
from torch import nn

from hierac.config import HPPOConfig
from hierac.heads import HEADS
from hierac.nn import MLP, init_layer
from hierac.spaces import Layout
from hierac.tree import ActionTree


class PolicyOutput(NamedTuple):
    """What evaluating given actions gives, batch first."""

    log_prob: torch.Tensor  # (B, n_heads): each head node's own log-probability (product nodes have no head)
    entropy: torch.Tensor | None  # (B, n_heads); None when not asked for
    active: torch.Tensor  # (B, n_heads) bool: is the node on the executed path
    value: torch.Tensor  # (B,)


class HybridActorCritic(nn.Module):
    """One head per node of ``tree`` (``nn.ModuleDict`` keyed by node name) on a shared encoder, one V(s).

    Every head produces a distribution and a sample for every state in parallel; the executed action is the
    path that the discrete samples select, with every child of a product node on it. A product node has no
    head. A node whose ``conditioned`` flag is set also sees the one-hot of its parent's choice (under product
    nodes: of the nearest discrete node above).
    """

    def __init__(self, tree: ActionTree, obs_dim: int, config: HPPOConfig | None = None):
        super().__init__()
        config = config or HPPOConfig()
        self.tree = tree
        self.layout = Layout(tree)
        self.encoder = MLP(obs_dim, config.hidden_sizes, config.activation)
        enc_dim = self.encoder.out_dim
        self.heads = nn.ModuleDict()
        for info in tree.head_nodes:
            in_dim = enc_dim + (tree.nodes[info.condition].size if info.conditioned else 0)
            self.heads[info.name] = HEADS[info.kind](info, in_dim, config)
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
        masks: torch.Tensor | None,
        discrete: torch.Tensor,
        continuous: torch.Tensor,
        entropy: bool = True,
    ) -> PolicyOutput:
        """Evaluate the given actions: every node's log-probability (and entropy), the executed path, V(s).

        Args:
            obs: (B, obs_dim) normalised observations.
            masks: (B, n_mask) bool, True where an option may be chosen; None: all allowed.
            discrete: (B, n_discrete) int64, every discrete node's choice (the actor's output).
            continuous: (B, n_continuous) raw samples in the normalised space (the actor's output).
            entropy: compute the entropies (``PolicyOutput.entropy`` is None otherwise).
        """
        layout = self.layout
        features = self.encoder(obs)  # (B, enc_dim)
        log_probs, entropies = [], []
        for info in layout.head_nodes:
            x = features
            if info.conditioned:
                choice = discrete[:, layout.column[info.condition]]
                x = torch.cat([features, nn.functional.one_hot(choice, layout.nodes[info.condition].size).float()], -1)
            if info.kind == "discrete":
                mask = None if masks is None else masks[:, layout.mask_slices[info.name]]
                action = discrete[:, layout.column[info.index]]
            else:
                mask, action = None, continuous[:, layout.slices[info.index]]
            log_prob, node_entropy = self.heads[info.name](x, mask, action, entropy)
            log_probs.append(log_prob)
            entropies.append(node_entropy)
        return PolicyOutput(
            log_prob=torch.stack(log_probs, -1),
            entropy=torch.stack(entropies, -1) if entropy else None,
            active=self.active(discrete),
            value=self.value(obs),
        )

    def active(self, discrete: torch.Tensor) -> torch.Tensor:
        """(B, n_heads) bool: whether each head node is on the executed path that ``discrete`` selects. The
        root is; a child of a discrete node is when its parent is and chose it; a child of a product node is
        when its parent is."""
        layout = self.layout
        actives: list[torch.Tensor] = []  # one per node of layout.nodes, product nodes included
        for info in layout.nodes:
            if info.parent is None:
                actives.append(torch.ones(discrete.shape[0], dtype=torch.bool, device=discrete.device))
            elif info.parent in layout.column:
                actives.append(actives[info.parent] & (discrete[:, layout.column[info.parent]] == info.option))
            else:
                actives.append(actives[info.parent])
        return torch.stack([actives[info.index] for info in layout.head_nodes], -1)

    def actor(self) -> Actor:
        """The actor as a numpy function that chooses actions (see :class:`Actor`)."""
        return Actor(self)


class Actor:
    """Chooses actions with a policy's current weights, in numpy: rollouts and acting go through here, the
    loss through :meth:`HybridActorCritic.forward`. It works on views of the weights, so it follows optimiser
    steps; a rollout's old log-probabilities are computed afterwards by the torch forward in one batched pass.
    """

    def __init__(self, policy: HybridActorCritic):
        self.layout = policy.layout
        self.encoder = policy.encoder.numpy_forward()
        self.samplers = [policy.heads[info.name].sampler() for info in self.layout.head_nodes]

    def __call__(
        self, obs: np.ndarray, masks: np.ndarray | None, deterministic: bool, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(discrete (B, n_discrete) int64, continuous (B, n_continuous) float32)`` for normalised ``obs``:
        a sample of every node (the mode if ``deterministic``), as :class:`hierac.spaces.Layout` orders them.

        Every node is sampled for every state, on the executed path or not (the heads run in parallel); a
        masked option is never chosen.
        """
        layout = self.layout
        features = self.encoder(obs)
        batch = obs.shape[0]
        discrete = np.zeros((batch, layout.n_discrete), dtype=np.int64)
        continuous = np.zeros((batch, layout.n_continuous), dtype=np.float32)
        for info, sample in zip(layout.head_nodes, self.samplers):
            x = features
            if info.conditioned:
                one_hot = np.eye(layout.nodes[info.condition].size, dtype=np.float32)[
                    discrete[:, layout.column[info.condition]]
                ]
                x = np.concatenate([features, one_hot], axis=-1)
            if info.kind == "discrete":
                mask = None if masks is None else masks[:, layout.mask_slices[info.name]]
                discrete[:, layout.column[info.index]] = sample(x, mask, deterministic, rng)
            else:
                continuous[:, layout.slices[info.index]] = sample(x, None, deterministic, rng)
        return discrete, continuous
