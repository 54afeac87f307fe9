"""The gymnasium bridge: codecs between a tree's per-node samples and an env's action format.

Inside hierac an action is a *flat* pair of arrays, one row per env:

- ``discrete``: ``(n_discrete_nodes,)`` int64, the option each discrete node chose (every node samples,
  whether or not it is on the executed path);
- ``continuous``: ``(n_continuous_dims,)`` float32, every continuous node's raw sample in the normalised
  ``[-1, 1]`` space, concatenated in tree order.

A codec turns such a row into an action the env accepts (rescaling to ``[low, high]`` and clipping) and back.
Three conventions are recognised automatically from the env's action space (:func:`make_codec`):

- ``"oneof"``: the canonical space of :meth:`ActionTree.to_space`: nested ``OneOf`` for discrete nodes, a ``Box``
  per continuous node, a ``Tuple`` or ``Dict`` per product node (either fits a product node, a ``Dict`` by
  key), ``MultiDiscrete``/``MultiBinary`` for a product of discrete leaves, and a ``Box`` of any shape (or
  dtype) whose flattened size and bounds are a continuous node's;
- ``"tuple"``: ``Tuple(Discrete(k), Tuple(Box_1, ..., Box_k))``, one box per option (gym-platform);
- ``"concat"``: ``Tuple(Discrete(k), Box(m_1 + ... + m_k))``, parameters concatenated in option order
  (gym-hybrid).

A ``Tuple(Discrete(k), ...)`` is read in the two-level conventions for a tree with a discrete root and as the
canonical space for a tree whose root is a product node.
"""

from __future__ import annotations

from typing import Any, ClassVar, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import concatenate, create_empty_array

from hierac.errors import TreeSpaceMismatch
from hierac.tree import ActionTree, ContinuousNode, DiscreteNode, NodeInfo, ProductNode, node_space

_EMPTY = np.zeros(0, dtype=np.float32)
# the spaces tree.to_space() builds with, which the canonical codec reads
_CANONICAL_SPACES = (
    spaces.OneOf,
    spaces.Discrete,
    spaces.Box,
    spaces.Tuple,
    spaces.Dict,
    spaces.MultiDiscrete,
    spaces.MultiBinary,
)


class Layout:
    """Where each node's sample lives in the flat ``discrete`` and ``continuous`` rows and in the mask row."""

    def __init__(self, tree: ActionTree):
        self.tree = tree
        self.nodes: list[NodeInfo] = tree.nodes
        self.head_nodes: list[NodeInfo] = tree.head_nodes  # the policy's per-node outputs follow this order
        self.discrete_nodes = [n for n in self.nodes if isinstance(n.node, DiscreteNode)]
        self.continuous_nodes = [n for n in self.nodes if isinstance(n.node, ContinuousNode)]
        self.column = {n.index: i for i, n in enumerate(self.discrete_nodes)}  # node -> discrete column
        self.slices: dict[int, slice] = {}  # node -> slice of the continuous row
        start = 0
        for n in self.continuous_nodes:
            self.slices[n.index] = slice(start, start + n.size)
            start += n.size
        self.n_continuous = start
        self.bounds = {  # hot path: cached
            n.index: (n.node.low, n.node.high) for n in self.nodes if isinstance(n.node, ContinuousNode)
        }
        self.leaves = {n.index for n in self.nodes if isinstance(n.node, DiscreteNode) and n.node.is_leaf}
        self.mask_slices: dict[str, slice] = {}  # discrete node name -> slice of the mask row
        start = 0
        for n in self.discrete_nodes:
            self.mask_slices[n.name] = slice(start, start + n.size)
            start += n.size
        self.n_mask = start
        # node -> its children by option (None: parameterless), for discrete and product nodes
        self.children: dict[int, list[int | None]] = {
            n.index: [None] * n.size for n in self.nodes if n.kind != "continuous"
        }
        for n in self.nodes:
            if n.parent is not None and n.option is not None:  # both or neither: None only at the root
                self.children[n.parent][n.option] = n.index

    @property
    def n_discrete(self) -> int:
        return len(self.discrete_nodes)

    def scale(self, index: int, raw: np.ndarray) -> np.ndarray:
        """Rescale a continuous node's raw sample from ``[-1, 1]`` to its bounds, clipping."""
        low, high = self.bounds[index]
        value = low + (np.clip(raw, -1.0, 1.0) + 1.0) * 0.5 * (high - low)
        return np.clip(value, low, high).astype(np.float32)  # float rounding must not step past a bound

    def unscale(self, index: int, value: np.ndarray) -> np.ndarray:
        low, high = self.bounds[index]
        return (2.0 * (np.asarray(value, dtype=np.float32) - low) / (high - low) - 1.0).astype(np.float32)


CODECS: dict[str, type[Codec]] = {}
"""Codec classes by ``name``: every subclass that sets its own ``name`` registers itself when defined, so that an
agent trained with it is loadable wherever its module has been imported."""


class Codec:
    """Converts flat rows to env actions and back. Subclasses implement :meth:`matches`, :meth:`encode`,
    :meth:`decode` and :meth:`space_for`, and set a unique ``name`` (saved with agents, found in :data:`CODECS`)."""

    name: ClassVar[str] = "codec"

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "name" not in cls.__dict__:  # an abstract intermediate class, or one that must still be named
            return
        known = CODECS.get(cls.name)
        if known is not None and (known.__module__, known.__qualname__) != (cls.__module__, cls.__qualname__):
            raise ValueError(f"codec name {cls.name!r} of {cls.__qualname__} is taken by {known.__qualname__}")
        CODECS[cls.name] = cls  # the same class defined again (a reloaded module) replaces the old one

    def __init__(self, tree: ActionTree, space: gym.Space):
        self.tree = tree
        self.layout = Layout(tree)
        self.space = space
        self._batch_out: dict[int, Any] = {}  # reused batched-action buffers, by batch size

    @classmethod
    def matches(cls, space: gym.Space) -> bool:
        """Whether ``space`` has this codec's structure (the tree is checked in ``__init__``)."""
        raise NotImplementedError

    def encode(self, discrete: np.ndarray, continuous: np.ndarray) -> Any:
        """One env action from one flat row."""
        raise NotImplementedError

    def decode(self, action: Any) -> tuple[np.ndarray, np.ndarray]:
        """The flat row of an env action (nodes off the executed path get 0)."""
        raise NotImplementedError

    @classmethod
    def space_for(cls, tree: ActionTree) -> gym.Space:
        """The env action space of this convention that fits ``tree`` exactly."""
        raise NotImplementedError

    def encode_batch(self, discrete: np.ndarray, continuous: np.ndarray) -> Any:
        """Env actions for a batch of rows, in the layout a gymnasium vector env with this space expects."""
        if isinstance(self.space, spaces.Discrete):  # one discrete node: vectorised
            return discrete[:, 0] + self.space.start
        if isinstance(self.space, spaces.Box):  # one continuous node: vectorised
            return self.layout.scale(0, continuous).reshape(-1, *self.space.shape).astype(self.space.dtype, copy=False)
        actions = [self.encode(d, c) for d, c in zip(discrete, continuous)]
        if len(actions) not in self._batch_out:
            self._batch_out[len(actions)] = create_empty_array(self.space, len(actions))
        return concatenate(self.space, actions, self._batch_out[len(actions)])


def _mismatch(tree: ActionTree, info: NodeInfo, expected: gym.Space, got: gym.Space) -> TreeSpaceMismatch:
    return TreeSpaceMismatch(
        f"node {info.name!r} ({info.path}, {info.kind}) of tree {tree.name!r} does not fit the env's action "
        f"space: the tree gives {expected!r}, the env has {got!r}"
    )


def _box_fits(node: ContinuousNode, space: gym.Space) -> bool:
    """Whether ``space`` is a Box with the node's bounds once flattened; where the Box is unbounded, any finite
    bound of the node fits (the tree then says which range of that parameter the policy acts in)."""
    if not isinstance(space, spaces.Box) or int(np.prod(space.shape)) != len(node.params):
        return False
    low, high = space.low.ravel(), space.high.ravel()
    low_fits = np.isclose(low, node.low) | (low == -np.inf)
    high_fits = np.isclose(high, node.high) | (high == np.inf)
    return bool(low_fits.all() and high_fits.all())


def is_empty_box(space: gym.Space) -> bool:
    return isinstance(space, spaces.Box) and space.shape == (0,)


class OneOfCodec(Codec):
    """The canonical convention: ``tree.to_space()`` (nested ``OneOf``, ``Tuple``/``Dict`` for product nodes), and
    the spaces that carry the same structure in another form: ``MultiDiscrete``/``MultiBinary`` for a product of
    discrete leaves, a ``Box`` of any shape or float dtype for a continuous node, ``Discrete(n, start)``."""

    name = "oneof"

    @classmethod
    def matches(cls, space: gym.Space) -> bool:
        return isinstance(space, _CANONICAL_SPACES)

    def __init__(self, tree: ActionTree, space: gym.Space):
        super().__init__(tree, space)
        self._spaces: dict[int, gym.Space] = {}  # node -> the env's subspace for it
        self._check(tree.nodes[0], space)

    def _check(self, info: NodeInfo, space: gym.Space) -> None:
        node = info.node
        self._spaces[info.index] = space
        if isinstance(node, ContinuousNode):
            if not _box_fits(node, space):
                raise _mismatch(self.tree, info, node_space(node), space)
        elif isinstance(node, ProductNode):
            self._check_product(info, node, space)
        elif node.is_leaf:
            if not (isinstance(space, spaces.Discrete) and space.n == info.size):
                raise _mismatch(self.tree, info, node_space(node), space)
        elif not (isinstance(space, spaces.OneOf) and len(space.spaces) == info.size):
            raise _mismatch(self.tree, info, node_space(node), space)
        else:
            for i, (key, child) in enumerate(zip(node.options, self.layout.children[info.index])):
                if child is not None:
                    self._check(self.tree.nodes[child], space.spaces[i])
                elif not is_empty_box(space.spaces[i]):
                    raise TreeSpaceMismatch(
                        f"option {key!r} of node {info.name!r} ({info.path}) of tree {self.tree.name!r} is "
                        f"parameterless, but the env's subspace {i} is {space.spaces[i]!r}; expected Box(shape=(0,))"
                    )

    def _check_product(self, info: NodeInfo, node: ProductNode, space: gym.Space) -> None:
        children = [self.tree.nodes[i] for i in self.layout.children[info.index] if i is not None]  # every one is
        if isinstance(space, (spaces.MultiDiscrete, spaces.MultiBinary)):
            sizes = np.full(space.shape, 2) if isinstance(space, spaces.MultiBinary) else space.nvec
            leaves = [c.size if isinstance(c.node, DiscreteNode) and c.node.is_leaf else -1 for c in children]
            if list(np.ravel(sizes)) != leaves:
                raise _mismatch(self.tree, info, node_space(node), space)
            return
        if isinstance(space, spaces.Dict) and set(space.spaces) == set(node.children):
            subspaces = [space.spaces[key] for key in node.children]
        elif isinstance(space, spaces.Tuple) and len(space.spaces) == len(children):
            subspaces = list(space.spaces)
        else:
            raise _mismatch(self.tree, info, node_space(node), space)
        for child, sub in zip(children, subspaces):
            self._check(child, sub)

    @classmethod
    def space_for(cls, tree: ActionTree) -> gym.Space:
        return tree.to_space()

    def encode(self, discrete: np.ndarray, continuous: np.ndarray) -> Any:
        return self._encode(0, discrete, continuous)

    def _encode(self, index: int, discrete: np.ndarray, continuous: np.ndarray) -> Any:
        layout, space = self.layout, self._spaces[index]
        if index in layout.slices:
            value = layout.scale(index, continuous[layout.slices[index]])
            return value.reshape(space.shape).astype(space.dtype, copy=False)
        if index in layout.column:
            choice = discrete[layout.column[index]]
            if index in layout.leaves:  # _check saw a Discrete here
                return np.int64(choice + cast(spaces.Discrete, space).start)
            child = layout.children[index][choice]
            return (np.int64(choice), _EMPTY if child is None else self._encode(child, discrete, continuous))
        children = cast("list[int]", layout.children[index])  # a product node: every child is a node
        if isinstance(space, (spaces.MultiDiscrete, spaces.MultiBinary)):
            row = discrete[[layout.column[c] for c in children]]
            return (row + np.ravel(getattr(space, "start", 0))).reshape(space.shape).astype(space.dtype)
        if isinstance(space, spaces.Dict):
            keys = list(cast(ProductNode, self.tree.nodes[index].node).children)
            return {key: self._encode(c, discrete, continuous) for key, c in zip(keys, children)}
        return tuple(self._encode(c, discrete, continuous) for c in children)

    def decode(self, action: Any) -> tuple[np.ndarray, np.ndarray]:
        discrete = np.zeros(self.layout.n_discrete, dtype=np.int64)
        continuous = np.zeros(self.layout.n_continuous, dtype=np.float32)
        self._decode(0, action, discrete, continuous)
        return discrete, continuous

    def _decode(self, index: int, action: Any, discrete: np.ndarray, continuous: np.ndarray) -> None:
        layout, space = self.layout, self._spaces[index]
        if index in layout.slices:
            continuous[layout.slices[index]] = layout.unscale(index, np.ravel(action))
        elif index in layout.leaves:
            discrete[layout.column[index]] = int(action) - int(cast(spaces.Discrete, space).start)
        elif index in layout.column:
            choice, sub = action
            discrete[layout.column[index]] = int(choice)
            child = layout.children[index][int(choice)]
            if child is not None:
                self._decode(child, sub, discrete, continuous)
        else:  # a product node: every child is a node
            children = cast("list[int]", layout.children[index])
            if isinstance(space, (spaces.MultiDiscrete, spaces.MultiBinary)):
                row = np.ravel(action) - np.ravel(getattr(space, "start", 0))
                discrete[[layout.column[c] for c in children]] = row
                return
            node = cast(ProductNode, self.tree.nodes[index].node)
            parts = [action[key] for key in node.children] if isinstance(space, spaces.Dict) else list(action)
            for child, part in zip(children, parts):
                self._decode(child, part, discrete, continuous)


def _two_level_root(tree: ActionTree, space: gym.Space | None = None) -> DiscreteNode:
    """The root of a two-level tree: a discrete node whose options are continuous nodes or None.

    Raises:
        TreeSpaceMismatch: the tree is not two-level (``space``: the env's space, named in the message).
    """
    root = tree.root
    if not isinstance(root, DiscreteNode) or any(
        c is not None and not isinstance(c, ContinuousNode) for c in root.options.values()
    ):
        given = "" if space is None else f"the env's action space {space!r} is a two-level parameterized space, but "
        raise TreeSpaceMismatch(
            f"{given}tree {tree.name!r} is not two-level (a discrete root whose options are continuous nodes or "
            "null), as the tuple and concat conventions need"
        )
    return root


def _option_boxes(tree: ActionTree) -> list[spaces.Box]:
    """One box per option of a two-level tree's root (shape (0,) for a parameterless option)."""
    return [
        spaces.Box(0.0, 0.0, (0,), np.float32) if child is None else cast(spaces.Box, node_space(child))
        for child in _two_level_root(tree).options.values()
    ]


def _two_level_params(space: gym.Space) -> gym.Space | None:
    """The parameter part of a ``Tuple(Discrete(k), params)`` space, or None for any other space."""
    if isinstance(space, spaces.Tuple) and len(space.spaces) == 2 and isinstance(space.spaces[0], spaces.Discrete):
        return space.spaces[1]
    return None


class _TwoLevelCodec(Codec):
    """Shared part of the ``Tuple(Discrete(k), ...)`` conventions: every option's parameters are sent."""

    space: spaces.Tuple  # Tuple(Discrete(k), params): what matches() accepts

    def __init__(self, tree: ActionTree, space: gym.Space):
        super().__init__(tree, space)
        _two_level_root(tree, space)
        root = tree.nodes[0]
        if self.space.spaces[0] != spaces.Discrete(root.size):
            raise _mismatch(tree, root, spaces.Discrete(root.size), self.space.spaces[0])
        # the continuous node index of each option (None for a parameterless option)
        self.option_nodes = self.layout.children[0]

    def _params(self, continuous: np.ndarray) -> list[np.ndarray]:
        return [
            _EMPTY if i is None else self.layout.scale(i, continuous[self.layout.slices[i]]) for i in self.option_nodes
        ]

    def _unparams(self, choice: Any, params: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        discrete = np.array([int(choice)], dtype=np.int64)
        continuous = np.zeros(self.layout.n_continuous, dtype=np.float32)
        for i, value in zip(self.option_nodes, params):
            if i is not None:
                continuous[self.layout.slices[i]] = self.layout.unscale(i, value)
        return discrete, continuous


class TupleCodec(_TwoLevelCodec):
    """``Tuple(Discrete(k), Tuple(Box_1, ..., Box_k))``: one parameter box per option (gym-platform)."""

    name = "tuple"

    @classmethod
    def matches(cls, space: gym.Space) -> bool:
        params = _two_level_params(space)
        return isinstance(params, spaces.Tuple) and all(isinstance(s, spaces.Box) for s in params.spaces)

    def __init__(self, tree: ActionTree, space: gym.Space):
        super().__init__(tree, space)
        boxes = cast(spaces.Tuple, self.space.spaces[1]).spaces  # matches() saw a Tuple of boxes
        if len(boxes) != len(self.option_nodes):
            raise _mismatch(tree, tree.nodes[0], tree.to_space(), space)
        for key, i, box, expected in zip(_two_level_root(tree).options, self.option_nodes, boxes, _option_boxes(tree)):
            if expected != box and not (i is None and is_empty_box(box)):
                info = tree.nodes[0] if i is None else tree.nodes[i]
                raise TreeSpaceMismatch(
                    f"option {key!r} (node {info.name!r}, {info.path}) of tree {tree.name!r} does not fit the "
                    f"env's parameter box: the tree gives {expected!r}, the env has {box!r}"
                )

    @classmethod
    def space_for(cls, tree: ActionTree) -> spaces.Tuple:
        return spaces.Tuple((spaces.Discrete(len(_two_level_root(tree).options)), spaces.Tuple(_option_boxes(tree))))

    def encode(self, discrete: np.ndarray, continuous: np.ndarray) -> Any:
        return (np.int64(discrete[0]), tuple(self._params(continuous)))

    def decode(self, action: Any) -> tuple[np.ndarray, np.ndarray]:
        return self._unparams(action[0], list(action[1]))


class ConcatCodec(_TwoLevelCodec):
    """``Tuple(Discrete(k), Box(m_1 + ... + m_k))``: all parameters concatenated in option order (gym-hybrid)."""

    name = "concat"

    @classmethod
    def matches(cls, space: gym.Space) -> bool:
        params = _two_level_params(space)
        return isinstance(params, spaces.Box) and len(params.shape) == 1

    def __init__(self, tree: ActionTree, space: gym.Space):
        super().__init__(tree, space)
        nodes = [tree.nodes[i].node for i in self.option_nodes if i is not None]
        expected = self.space_for(tree).spaces[1]
        if expected != self.space.spaces[1]:
            raise TreeSpaceMismatch(
                f"the parameters of tree {tree.name!r} (nodes {[n.name for n in nodes]}, concatenated in option "
                f"order) give {expected!r}, the env's parameter box is {self.space.spaces[1]!r}"
            )
        sizes = [0 if i is None else tree.nodes[i].size for i in self.option_nodes]
        self._splits = np.cumsum(sizes)[:-1]

    @classmethod
    def space_for(cls, tree: ActionTree) -> spaces.Tuple:
        boxes = _option_boxes(tree)
        low, high = np.concatenate([b.low for b in boxes]), np.concatenate([b.high for b in boxes])
        return spaces.Tuple(
            (spaces.Discrete(len(_two_level_root(tree).options)), spaces.Box(low, high, dtype=np.float32))
        )

    def encode(self, discrete: np.ndarray, continuous: np.ndarray) -> Any:
        return (np.int64(discrete[0]), np.concatenate(self._params(continuous)))

    def decode(self, action: Any) -> tuple[np.ndarray, np.ndarray]:
        return self._unparams(action[0], np.split(np.asarray(action[1], dtype=np.float32), self._splits))


def codec_class(codec: str | type[Codec]) -> type[Codec]:
    """The registered codec class of a name, or a codec class itself once checked to be the one its name finds.

    Raises:
        ValueError: an unknown name, or a class that saved agents could not find again by its name.
    """
    if isinstance(codec, str):
        if codec not in CODECS:
            raise ValueError(
                f"unknown codec {codec!r}; known: {sorted(CODECS)} (a Codec subclass with its own name registers "
                "itself when its module is imported: import that module first)"
            )
        return CODECS[codec]
    if not (isinstance(codec, type) and issubclass(codec, Codec)):
        raise ValueError(f"codec must be a codec name or a Codec subclass; got {codec!r}")
    if CODECS.get(codec.name) is not codec:
        raise ValueError(
            f"codec class {codec.__qualname__} has no name of its own (it has {codec.name!r}): set a unique "
            '`name = "..."` on it, so that agents trained with it can be saved and loaded'
        )
    return codec


def make_codec(tree: ActionTree, space: gym.Space, codec: str | type[Codec] | None = None) -> Codec:
    """The codec between ``tree`` and the env's action ``space``, chosen from the space's shape.

    Args:
        tree: the action tree.
        space: the env's (single, not batched) action space.
        codec: a codec name from :data:`CODECS` or a :class:`Codec` subclass, to skip the automatic choice.

    Raises:
        TreeSpaceMismatch: the space has none of the known shapes, or the tree does not fit it.
    """
    if codec is not None:
        return codec_class(codec)(tree, space)
    check_supported(space)
    # a Tuple(Discrete, ...) space is a two-level convention for a discrete root, the canonical space of a product
    order = (OneOfCodec,) if isinstance(tree.root, ProductNode) else (TupleCodec, ConcatCodec, OneOfCodec)
    for cls in order:
        if cls.matches(space):
            return cls(tree, space)
    raise TreeSpaceMismatch(
        f"the env's action space {space!r} has no known convention for tree {tree.name!r}; expected a nested "
        "OneOf (tree.to_space()), Tuple(Discrete(k), Tuple(Box_1..Box_k)) or Tuple(Discrete(k), Box(m)); "
        "pass codec= for another convention"
    )


_UNSUPPORTED = (spaces.Text, spaces.Graph, spaces.Sequence)


def check_supported(space: gym.Space, where: str = "action space") -> None:
    """Raise TreeSpaceMismatch for spaces no action tree can express (Text, Graph, Sequence), anywhere inside."""
    if isinstance(space, _UNSUPPORTED):
        raise TreeSpaceMismatch(
            f"the env's {where} is {space!r}: {type(space).__name__} spaces have no fixed size, so no action tree "
            "fits them; hierac supports Discrete, Box, MultiDiscrete, MultiBinary, Tuple, Dict and OneOf"
        )
    if isinstance(space, spaces.Dict):
        for key, sub in space.spaces.items():
            check_supported(sub, f"{where}[{key!r}]")
    elif isinstance(space, (spaces.Tuple, spaces.OneOf)):
        for i, sub in enumerate(space.spaces):
            check_supported(sub, f"{where}[{i}]")
