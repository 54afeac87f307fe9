"""Inferring an action tree from an env's action space (``tree=None``), with generated names.

Every space built of ``Discrete``, ``Box``, ``MultiDiscrete``, ``MultiBinary``, ``Tuple``, ``Dict`` and ``OneOf``
has a tree whose canonical space (:meth:`ActionTree.to_space`) it is, up to a ``Box``'s shape and dtype and a
``Discrete``'s start, which the codec carries (:class:`hierac.spaces.OneOfCodec`).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hierac.spaces import TreeSpaceMismatch, TupleCodec, check_supported, is_empty_box
from hierac.tree import ActionTree


def infer_tree(space: gym.Space, name: str = "inferred") -> ActionTree:
    """A tree for an env's action space, with generated names: root ``action``; a ``Discrete`` becomes a discrete
    leaf (options ``o0, o1, ...``), a ``Box`` a continuous node (params ``p0, p1, ...``, flattened), a ``OneOf``
    a discrete node, a ``Tuple`` or ``Dict`` a product node (its children named by the Dict's keys where
    unique, else ``<parent>_<key>``), a ``MultiDiscrete``/``MultiBinary`` a product of discrete leaves.
    ``Tuple(Discrete(k), Tuple(Box_1..Box_k))`` is read as gym-platform's two-level convention.

    Raises:
        TreeSpaceMismatch: the space cannot be read as a tree (infinite bounds, an empty space, a Text, Graph
            or Sequence space anywhere inside).
    """
    check_supported(space)
    return ActionTree(name=name, root={"name": "action", **_infer_node(space, "action", {"action"})})


def _child_name(key: str, parent: str, used: set[str]) -> str:
    name = key if key not in used else f"{parent}_{key}"
    while name in used:
        name += "_"
    used.add(name)
    return name


def _platform_boxes(space: gym.Space) -> list[gym.Space] | None:
    """The option boxes of gym-platform's ``Tuple(Discrete(k), Tuple(Box_1..Box_k))``, None for any other space."""
    if isinstance(space, spaces.Tuple) and TupleCodec.matches(space):
        choice, params = space.spaces
        if isinstance(choice, spaces.Discrete) and isinstance(params, spaces.Tuple) and len(params.spaces) == choice.n:
            return list(params.spaces)
    return None


def _infer_node(space: gym.Space, name: str, used: set[str]) -> dict[str, Any]:
    if isinstance(space, spaces.Discrete):
        return {"kind": "discrete", "options": {f"o{i}": None for i in range(space.n)}}
    if isinstance(space, spaces.Box) and space.shape and int(np.prod(space.shape)) > 0:
        low, high = space.low.ravel(), space.high.ravel()
        if not (np.isfinite(low).all() and np.isfinite(high).all()):
            raise TreeSpaceMismatch(
                f"cannot infer a tree from {space!r} at node {name!r}: bounds must be finite; pass a tree whose "
                "continuous node gives each unbounded parameter the finite range to act in"
            )
        if fixed := [i for i, (lo, hi) in enumerate(zip(low, high)) if not lo < hi]:
            raise TreeSpaceMismatch(
                f"cannot infer a tree from {space!r} at node {name!r}: parameter p{fixed[0]} (flat index "
                f"{fixed[0]}) has low {low[fixed[0]]:g} and high {high[fixed[0]]:g}, no range to choose from; wrap "
                "the env (a gymnasium ActionWrapper) to fix that entry and leave it out of the action space"
            )
        params = {f"p{i}": [float(lo), float(hi)] for i, (lo, hi) in enumerate(zip(low, high))}
        return {"kind": "continuous", "params": params}
    if isinstance(space, (spaces.MultiDiscrete, spaces.MultiBinary)):
        sizes = np.full(space.shape, 2) if isinstance(space, spaces.MultiBinary) else space.nvec
        children: dict[str, gym.Space] = {str(i): spaces.Discrete(int(n)) for i, n in enumerate(np.ravel(sizes))}
        kind = "multi_binary" if isinstance(space, spaces.MultiBinary) else "multi_discrete"
        return _infer_product(children, name, used, kind)
    if isinstance(space, spaces.Dict):
        return _infer_product({str(k): sub for k, sub in space.spaces.items()}, name, used, "dict")
    if isinstance(space, spaces.OneOf):
        subspaces = list(space.spaces)
    elif (boxes := _platform_boxes(space)) is not None:
        subspaces = boxes
    elif isinstance(space, spaces.Tuple):
        return _infer_product({str(i): sub for i, sub in enumerate(space.spaces)}, name, used, "tuple")
    else:
        raise TreeSpaceMismatch(f"cannot infer a tree from {space!r} at node {name!r}: unsupported or empty space")
    options: dict[str, Any] = {}
    for i, sub in enumerate(subspaces):
        child = _child_name(f"{name}_{i}", name, used)
        options[f"o{i}"] = None if is_empty_box(sub) else {"name": child, **_infer_node(sub, child, used)}
    return {"kind": "discrete", "options": options}


def _infer_product(parts: dict[str, gym.Space], name: str, used: set[str], form: str) -> dict[str, Any]:
    if not parts:
        raise TreeSpaceMismatch(f"cannot infer a tree at node {name!r}: an empty {form} space has no action")
    children = {}
    for key, sub in parts.items():
        child = key if form == "dict" else f"{name}_{key}"
        child = _child_name(child, name, used)
        children[key] = {"name": child, **_infer_node(sub, child, used)}
    return {"kind": "product", "children": children, "space": form}
