"""Two-level trees for the baselines, and their discretisation for DQN.

The baselines handle the parameterized (two-level) case only: a discrete root whose options are continuous nodes
or ``null``. :func:`two_level_options` checks that. :func:`discretise` turns such a tree into one discrete action
per (option, grid point): each continuous node becomes the Cartesian product of a grid over each of its params,
and a parameterless option stays one action.

Grid sizes, per parameter, resolve in this order (first match wins):

1. ``sizes["node.param"]`` then ``sizes["param"]`` (the user's, e.g. ``DQNConfig.grid_sizes``);
2. the paper's grid for a bundled tree, :data:`PAPER_GRIDS` ``[tree.name]``, looked up the same way;
3. ``default``.

Bundled trees then give the paper's action counts: Catching Point 15 directions + CATCH = 16; Moving 11 powers
+ 11 directions + BRAKE = 23; Chase and Attack 15 + 15 directions = 30; Half Field Football 6 powers x 8
directions for DASH and KICK and 8 directions for TURN = 48 + 8 + 48 = 104. (The paper gives only the totals and,
for Football, 6 powers and 8 directions; the splits for the other three are ours.)

This module knows nothing of torch.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Literal, cast

import numpy as np

from hierac.spaces import Layout
from hierac.tree import ActionTree, ContinuousNode, DiscreteNode

PAPER_GRIDS: dict[str, dict[str, int]] = {
    "catching_point": {"direction": 15},
    "moving": {"power": 11, "direction": 11},
    "chase_attack": {"direction": 15},
    "half_field_football": {"power": 6, "direction": 8},
}

Spacing = Literal["centres", "endpoints"]


def two_level_options(tree: ActionTree, algo: str) -> list[int | None]:
    """The continuous node index of each root option (None for a parameterless one).

    Raises:
        ValueError: ``tree`` is not two-level; the message names the tree and the offending node.
    """
    expected = "a discrete root whose options are continuous nodes or null"
    if not isinstance(tree.root, DiscreteNode):
        raise ValueError(
            f"{algo} needs a two-level tree ({expected}); the root of tree {tree.name!r} is a {tree.root.kind} "
            "node: use algo='hppo' for such trees"
        )
    for key, child in tree.root.options.items():
        if child is not None and not isinstance(child, ContinuousNode):
            raise ValueError(
                f"{algo} needs a two-level tree ({expected}); tree {tree.name!r} has a {child.kind} node "
                f"{child.name!r} at root.options.{key} (depth {tree.depth}): use algo='hppo' for such trees"
            )
    return Layout(tree).children[0]


def grid_values(n: int, spacing: Spacing = "centres") -> np.ndarray:
    """``n`` values in the normalised ``[-1, 1]`` space.

    ``"centres"``: the centres of ``n`` equal bins, so a circular parameter (an angle in ``[-pi, pi]``) gets ``n``
    distinct, evenly spaced values and the worst error is half a bin. ``"endpoints"``: ``low`` to ``high``
    inclusive. One value is the middle of the range either way.
    """
    if n == 1:
        return np.zeros(1, dtype=np.float32)
    if spacing == "centres":
        return (-1.0 + (2.0 * np.arange(n) + 1.0) / n).astype(np.float32)
    return np.linspace(-1.0, 1.0, n, dtype=np.float32)


def grid_size(tree: ActionTree, node: str, param: str, sizes: dict[str, int], default: int) -> int:
    """The number of grid values of ``node.param``: the user's, else the paper's for this tree, else default."""
    for table in (sizes, PAPER_GRIDS.get(tree.name, {})):
        for key in (f"{node}.{param}", param):
            if key in table:
                return table[key]
    return default


@dataclass(frozen=True)
class DiscreteActions:
    """A discretised two-level tree: action ``a`` is root option ``option[a]`` with parameters ``params[a]``.

    ``params`` is a flat continuous row (``(n_actions, n_continuous)``, normalised ``[-1, 1]``) in
    :class:`~hierac.spaces.Layout` order, with every option's parameters filled: the chosen option's grid point,
    the middle of the range for the others.
    """

    tree: ActionTree
    option: np.ndarray  # (n_actions,) int64: root option of each action
    params: np.ndarray  # (n_actions, n_continuous) float32
    names: list[str]  # e.g. "dash(power=58.3, direction=-22.5)", in the tree's units

    def __len__(self) -> int:
        return len(self.option)


def discretise(
    tree: ActionTree, sizes: dict[str, int] | None = None, default: int = 11, spacing: Spacing = "centres"
) -> DiscreteActions:
    """One discrete action per (option, grid point) of a two-level tree (see the module docstring for sizes).

    Raises:
        ValueError: ``tree`` is not two-level.
    """
    option_nodes = two_level_options(tree, "discretise")
    layout = Layout(tree)
    options, rows, names = [], [], []
    root = cast(DiscreteNode, tree.root)  # two_level_options checked it
    for option, (key, index) in enumerate(zip(root.options, option_nodes)):
        row = np.zeros(layout.n_continuous, dtype=np.float32)
        if index is None:
            options.append(option)
            rows.append(row)
            names.append(key)
            continue
        info = tree.nodes[index]
        node = info.node
        assert isinstance(node, ContinuousNode)
        axes = [grid_values(grid_size(tree, info.name, p, sizes or {}, default), spacing) for p in node.params]
        for point in itertools.product(*axes):
            row = row.copy()
            row[layout.slices[index]] = point
            value = layout.scale(index, np.asarray(point, dtype=np.float32))
            options.append(option)
            rows.append(row)
            names.append(f"{key}({', '.join(f'{p}={v:.3g}' for p, v in zip(node.params, value))})")
    return DiscreteActions(tree, np.asarray(options, dtype=np.int64), np.stack(rows), names)
