"""The hybrid actor-critic: one sub-actor head per tree node on a shared state encoder, and one critic V(s)."""

from __future__ import annotations

from collections.abc import Mapping
from collections.abc import Set as AbstractSet
from typing import NamedTuple, cast

import numpy as np
import torch
from torch import nn

from hierac.config import HPPOConfig
from hierac.heads import HEADS, CategoricalHead, ContinuousHead, GaussianHead, Head, bound_excess, gaussian_terms
from hierac.nn import MLP, init_layer
from hierac.spaces import Layout
from hierac.tree import ActionTree

WIDE = 8  # sibling Gaussian heads evaluated as one batch from this many on (fewer: one by one, as cheap)


class PolicyOutput(NamedTuple):
    """What evaluating given actions gives, batch first."""

    log_prob: torch.Tensor  # (B, n_heads): each head node's own log-probability (product nodes have no head)
    entropy: torch.Tensor | None  # (B, n_heads); None when not asked for
    active: torch.Tensor  # (B, n_heads) bool: is the node on the executed path
    value: torch.Tensor  # (B,)
    # per head: a discrete node's (B, k) option probabilities (0 where masked), None for other nodes; None when
    # not asked for
    option_probs: tuple[torch.Tensor | None, ...] | None = None
    # (B, n_heads): a continuous node's Gaussian means past their bounds (heads.bound_excess), 0 elsewhere; None
    # when not asked for
    excess: torch.Tensor | None = None


class _Group(NamedTuple):
    """Sibling Gaussian heads evaluated as one batch (see :meth:`HybridActorCritic._wide_groups`)."""

    parent_column: int  # the parent's column of the discrete row
    parent_position: int  # the parent's head position
    condition: int | None  # the node whose one-hot the heads also see
    of_option: torch.Tensor  # (parent's options,) the member each option is, -1 for options outside the group
    positions: torch.Tensor  # (G,) each member's head position
    names: list[str]  # each member's node name
    columns: torch.Tensor  # (G, size) each member's columns of the continuous row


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
            in_dim = enc_dim + (tree.nodes[info.condition].size if info.condition is not None else 0)
            self.heads[info.name] = HEADS[info.kind](info, in_dim, config)
        if config.share_encoder:
            self.critic_trunk = None
            critic_dim = enc_dim
        else:
            sizes = config.critic_hidden_sizes if config.critic_hidden_sizes is not None else config.hidden_sizes
            self.critic_trunk = MLP(obs_dim, sizes, config.activation)
            critic_dim = self.critic_trunk.out_dim
        self.critic_out = init_layer(nn.Linear(critic_dim, 1), 1.0)
        self.groups = self._wide_groups()
        self.grouped = {position for group in self.groups for position in group.positions.tolist()}
        self.gaussians = [module for module in self.heads.modules() if isinstance(module, GaussianHead)]

    def cap_std_(self) -> None:
        """After an optimiser step: every Gaussian head's state-independent log-std back under its cap."""
        for head in self.gaussians:
            head.cap_()

    def _wide_groups(self) -> list[_Group]:
        """The children of one discrete node whose heads are Gaussians of one size on one input, where there are
        at least :data:`WIDE` of them (a flat one-of over many parameterized options)."""
        layout = self.layout
        position = {info.index: i for i, info in enumerate(layout.head_nodes)}
        siblings: dict[tuple[int, int, int | None], list[int]] = {}
        for i, info in enumerate(layout.head_nodes):
            head = self.heads[info.name]
            if info.parent in layout.column and isinstance(head, ContinuousHead) and head.von_mises is None:
                siblings.setdefault((info.parent, info.size, info.condition), []).append(i)
        groups = []
        for (parent, size, condition), members in siblings.items():
            if len(members) < WIDE:
                continue
            infos = [layout.head_nodes[i] for i in members]
            of_option = torch.full((layout.nodes[parent].size,), -1, dtype=torch.long)
            of_option[[info.option for info in infos]] = torch.arange(len(infos))
            groups.append(_Group(
                parent_column=layout.column[parent], parent_position=position[parent], condition=condition,
                of_option=of_option, positions=torch.tensor(members),
                names=[info.name for info in infos],
                columns=torch.tensor([layout.slices[info.index].start for info in infos]).unsqueeze(-1)
                + torch.arange(size),
            ))  # fmt: skip
        return groups

    def _group_terms(
        self,
        group: _Group,
        features: torch.Tensor,
        discrete: torch.Tensor,
        continuous: torch.Tensor,
        active: torch.Tensor,
        entropy: bool,
        excess: bool,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
        """``(rows, head positions, log_prob, entropy, bound excess)`` of a group's heads on the rows where one of
        them is on the path: each row's own head, its weights gathered, in one batched product (the entropy and
        the excess None unless asked for)."""
        member = group.of_option[discrete[:, group.parent_column]]  # (B,) -1: another option was chosen
        rows = (active[:, group.parent_position] & (member >= 0)).nonzero().squeeze(-1)
        member = member[rows]
        x = features[rows]
        if group.condition is not None:
            choice = discrete[rows, self.layout.column[group.condition]]
            x = torch.cat([x, nn.functional.one_hot(choice, self.layout.nodes[group.condition].size).float()], -1)
        # _wide_groups took ContinuousHeads with no von Mises part: each is one GaussianHead
        heads = cast("list[GaussianHead]", [self.heads[name].gaussian for name in group.names])

        def linear(layers: list[nn.Linear], inputs: torch.Tensor) -> torch.Tensor:
            weight = torch.stack([layer.weight for layer in layers])[member]  # (R, m, in)
            return (weight @ inputs.unsqueeze(-1)).squeeze(-1) + torch.stack([layer.bias for layer in layers])[member]

        mean = linear([head.mean for head in heads], x)
        if heads[0].state_std:
            log_std = linear(cast("list[nn.Linear]", [head.log_std for head in heads]), x)
        else:
            log_std = torch.stack(cast("list[torch.Tensor]", [head.log_std for head in heads]))[member]
        action = continuous[rows.unsqueeze(-1), group.columns[member]]
        log_prob, ent = gaussian_terms(mean, log_std, action, heads[0].log_std_range, entropy)
        if not excess:
            return rows, group.positions[member], log_prob, ent, None
        std = log_std.clamp(*heads[0].log_std_range).exp()
        if not heads[0].bound_encoder:  # as GaussianHead.bound_excess: the penalty moves the mean layers alone
            mean = linear([head.mean for head in heads], x.detach())
        return rows, group.positions[member], log_prob, ent, bound_excess(mean, std, heads[0].bound_margin)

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
        option_probs: bool = False,
        excess: bool = False,
    ) -> PolicyOutput:
        """Evaluate the given actions: every node's log-probability (and entropy), the executed path, V(s).

        Args:
            obs: (B, obs_dim) normalised observations.
            masks: (B, n_mask) bool, True where an option may be chosen; None: all allowed.
            discrete: (B, n_discrete) int64, every discrete node's choice (the actor's output).
            continuous: (B, n_continuous) raw samples in the normalised space (the actor's output).
            entropy: compute the entropies (``PolicyOutput.entropy`` is None otherwise).
            option_probs: compute ``PolicyOutput.option_probs`` (None otherwise).
            excess: compute ``PolicyOutput.excess`` (None otherwise).
        """
        layout = self.layout
        features = self.encoder(obs)  # (B, enc_dim)
        active = self.active(discrete)
        idle = (~active.any(0)).tolist()
        zeros = features.new_zeros(obs.shape[0])
        log_probs, entropies, excesses = [], [], []
        probs: list[torch.Tensor | None] = []
        for column, info in enumerate(layout.head_nodes):
            excesses.append(zeros)
            probs.append(None)
            if idle[column] or column in self.grouped:  # on no row's path: its terms are weighted 0
                log_probs.append(zeros)
                entropies.append(zeros)
                continue
            x = features
            if info.condition is not None:  # info.conditioned, spelled out so the index's type narrows
                choice = discrete[:, layout.column[info.condition]]
                x = torch.cat([features, nn.functional.one_hot(choice, layout.nodes[info.condition].size).float()], -1)
            if info.kind == "discrete":
                mask = None if masks is None else masks[:, layout.mask_slices[info.name]]
                action = discrete[:, layout.column[info.index]]
            else:
                mask, action = None, continuous[:, layout.slices[info.index]]
            head = self.heads[info.name]
            log_prob, node_entropy = head(x, mask, action, entropy)
            if option_probs and isinstance(head, CategoricalHead):
                probs[-1] = head.option_probs(x, mask)
            if excess and isinstance(head, ContinuousHead):
                excesses[-1] = head.bound_excess(x)
            log_probs.append(log_prob)
            entropies.append(node_entropy)
        log_prob = torch.stack(log_probs, -1)
        node_entropy = torch.stack(entropies, -1) if entropy else None
        node_excess = torch.stack(excesses, -1) if excess else None
        for group in self.groups:
            rows, positions, group_log_prob, group_entropy, group_excess = self._group_terms(
                group, features, discrete, continuous, active, entropy, excess
            )
            log_prob = log_prob.index_put((rows, positions), group_log_prob)
            if node_entropy is not None and group_entropy is not None:  # both or neither: entropy asked for
                node_entropy = node_entropy.index_put((rows, positions), group_entropy)
            if node_excess is not None and group_excess is not None:  # both or neither: excess asked for
                node_excess = node_excess.index_put((rows, positions), group_excess)
        return PolicyOutput(
            log_prob=log_prob,
            entropy=node_entropy,
            active=active,
            value=self.value(obs),
            option_probs=tuple(probs) if option_probs else None,
            excess=node_excess,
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
        heads = cast("Mapping[str, Head]", policy.heads)  # a ModuleDict of heads
        self.samplers = [heads[info.name].sampler() for info in self.layout.head_nodes]
        self.idlers = [heads[info.name].idler() for info in self.layout.head_nodes]
        self.position = {info.index: i for i, info in enumerate(self.layout.head_nodes)}  # node -> its head

    def __call__(
        self,
        obs: np.ndarray,
        masks: np.ndarray | None,
        deterministic: bool | AbstractSet[str],
        rng: np.random.Generator,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(discrete (B, n_discrete) int64, continuous (B, n_continuous) float32)`` for normalised ``obs``:
        a sample of every node (the mode if ``deterministic``; a set of node names takes the mode at those
        nodes and samples the others), as :class:`hierac.spaces.Layout` orders them.

        Every node on some state's executed path is sampled for every state (the heads run in parallel); a
        node on none is skipped where its head can draw its share of ``rng`` without sampling (its entries
        are 0), so that a tree of many options costs what its executed paths do. A masked option is never
        chosen.
        """
        layout = self.layout
        features = self.encoder(obs)
        batch = obs.shape[0]
        discrete = np.zeros((batch, layout.n_discrete), dtype=np.int64)
        continuous = np.zeros((batch, layout.n_continuous), dtype=np.float32)
        # per node of layout.nodes: may it be on some row's path (its parent may be, and some row chose it)
        live = np.zeros(len(layout.nodes), dtype=bool)
        chosen: dict[int, np.ndarray] = {}  # discrete node index -> which of its options some row chose
        for info in layout.nodes:
            if info.parent is None:
                live[info.index] = True
            elif info.parent in chosen:
                live[info.index] = live[info.parent] and chosen[info.parent][info.option]
            else:  # under a product node, or a product node under a discrete one (set when its parent was)
                live[info.index] = live[info.parent]
            if not info.has_head:
                continue
            position = self.position[info.index]
            idle = self.idlers[position]
            mode = deterministic if isinstance(deterministic, bool) else info.name in deterministic
            if not live[info.index] and idle is not None:
                idle(batch, mode, rng)
                continue
            sample = self.samplers[position]
            x = features
            if info.condition is not None:  # info.conditioned, spelled out so the index's type narrows
                one_hot = np.eye(layout.nodes[info.condition].size, dtype=np.float32)[
                    discrete[:, layout.column[info.condition]]
                ]
                x = np.concatenate([features, one_hot], axis=-1)
            if info.kind == "discrete":
                mask = None if masks is None else masks[:, layout.mask_slices[info.name]]
                discrete[:, layout.column[info.index]] = sample(x, mask, mode, rng)
                chosen[info.index] = np.bincount(discrete[:, layout.column[info.index]], minlength=info.size) > 0
            else:
                continuous[:, layout.slices[info.index]] = sample(x, None, mode, rng)
        return discrete, continuous
