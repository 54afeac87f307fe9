"""Action trees: the declaration of a parameterized or hierarchical action space.

An action is chosen by walking a tree. A ``discrete`` node chooses one of its ``options``; an option leads to
a child node or to nothing (a parameterless action). A ``continuous`` node is a vector of named parameters,
each with finite ``[low, high]`` bounds. A discrete node whose options are all ``null`` is a discrete leaf.
A ``product`` node chooses nothing itself: when it is on the executed path, every one of its ``children`` acts
(a car steers, throttles and shifts gear at once); its env space is a gymnasium ``Tuple`` or ``Dict``.

Trees are pydantic models, loaded from YAML (``yaml.safe_load`` only), YAML text or a dict::

    name: moving
    root:
      kind: discrete
      name: action
      options:
        accelerate: {kind: continuous, params: {power: [0.0, 1.0]}}
        turn:       {kind: continuous, params: {direction: [-1.0, 1.0]}}
        brake:      null

A product node (every child acts; ``space: dict`` makes its env space a ``Dict`` keyed by the children's keys)::

    root:
      kind: product
      space: dict
      children:
        steer: {kind: continuous, params: {angle: [-1.0, 1.0]}}
        gear:  {kind: discrete, options: {low: null, high: null}}

This module knows nothing of torch.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Annotated, Any, Literal

import gymnasium as gym
import networkx as nx
import numpy as np
import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, model_validator

from hierac.bundled import bundled_tree_name, bundled_tree_text, bundled_trees
from hierac.errors import SeamWarning, TreeError

Conditioning = Literal["none", "parent"]
FULL_TURNS = (2 * math.pi, 360.0)  # the span of an angle's bounds in radians or in degrees


def _check_bounds(bounds: tuple[float, float]) -> tuple[float, float]:
    low, high = bounds
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"bounds must be finite numbers, got [{low}, {high}]")
    if not low < high:
        raise ValueError(f"bounds must satisfy low < high, got [{low}, {high}]")
    return bounds


Bounds = Annotated[tuple[float, float], AfterValidator(_check_bounds)]


class _NodeBase(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str | None = Field(None, min_length=1, description="Unique node name; defaults to the option name.")
    conditioning: Conditioning | None = Field(
        None, description="'parent': the head also sees the parent's choice (one-hot). None: the tree's."
    )


class DiscreteNode(_NodeBase):
    """Choose one of ``options``; each option leads to a child node or to ``None`` (no parameters)."""

    kind: Literal["discrete"]
    options: dict[str, Node | None] = Field(min_length=1, description="Ordered: the env's index order.")

    @model_validator(mode="before")
    @classmethod
    def _children_default_to_option_names(cls, data: Any) -> Any:
        return _names_default_to_keys(data, "options")

    @property
    def is_leaf(self) -> bool:
        """A discrete node whose options are all ``None`` is a discrete leaf."""
        return all(child is None for child in self.options.values())


def _names_default_to_keys(data: Any, field: str) -> Any:
    """Give each child in ``data[field]`` (a mapping) its key as ``name`` unless it has one."""
    if isinstance(data, dict) and isinstance(data.get(field), dict):
        children = {
            key: {"name": str(key), **child} if isinstance(child, dict) and "name" not in child else child
            for key, child in data[field].items()
        }
        data = {**data, field: children}
    return data


class ContinuousNode(_NodeBase):
    """A vector of named real parameters, each in a finite ``[low, high]``."""

    kind: Literal["continuous"]
    params: dict[str, Bounds] = Field(min_length=1, description="Ordered: the env's Box order.")
    periodic: tuple[str, ...] = Field(
        (),
        description="Parameters whose [low, high] is one full turn (angles): H-PPO draws them from a von Mises "
        "distribution, so the policy has no seam where low meets high.",
    )

    not_periodic: tuple[str, ...] = Field(
        (),
        description="Parameters whose [low, high] is one full turn but that keep a Gaussian (no seam warning).",
    )

    @model_validator(mode="after")
    def _periodic_names_are_params(self) -> ContinuousNode:
        for key in ("periodic", "not_periodic"):
            unknown = [name for name in getattr(self, key) if name not in self.params]
            if unknown:
                raise ValueError(f"{key} names {unknown} are not parameters of this node (it has {list(self.params)})")
        if both := sorted(set(self.periodic) & set(self.not_periodic)):
            raise ValueError(f"parameters {both} are in both periodic and not_periodic")
        return self

    @property
    def unmarked_full_turns(self) -> list[str]:
        """Parameters whose bounds span one full turn (2 pi or 360) that are neither periodic nor not_periodic."""
        marked = set(self.periodic) | set(self.not_periodic)
        return [
            name
            for name, (low, high) in self.params.items()
            if name not in marked and any(math.isclose(high - low, turn, rel_tol=1e-4) for turn in FULL_TURNS)
        ]

    @property
    def low(self) -> np.ndarray:
        return np.array([b[0] for b in self.params.values()], dtype=np.float32)

    @property
    def high(self) -> np.ndarray:
        return np.array([b[1] for b in self.params.values()], dtype=np.float32)


class ProductNode(_NodeBase):
    """All of ``children`` act at once (each with its own head); the node itself has no head and chooses nothing.

    Its env space is ``Tuple`` of the children's spaces in order (``space: tuple``) or ``Dict`` keyed by the
    children's keys (``space: dict``).
    """

    kind: Literal["product"]
    children: dict[str, Node] = Field(min_length=1, description="Ordered: the env's Tuple order.")
    space: Literal["tuple", "dict", "multi_discrete", "multi_binary"] = Field(
        "tuple",
        description="The env space: a gymnasium Tuple or Dict of the children's spaces; MultiDiscrete (every "
        "child a discrete leaf) or MultiBinary (every child a discrete leaf of two options).",
    )

    @model_validator(mode="before")
    @classmethod
    def _children_default_to_keys(cls, data: Any) -> Any:
        return _names_default_to_keys(data, "children")

    @model_validator(mode="after")
    def _fits_its_space(self) -> ProductNode:
        if self.conditioning is not None:
            raise ValueError("a product node has no head to condition; set `conditioning` on its children")
        binary = self.space == "multi_binary"
        for key, child in self.children.items() if self.space.startswith("multi_") else ():
            if not (isinstance(child, DiscreteNode) and child.is_leaf) or (binary and len(child.options) != 2):
                raise ValueError(
                    f"space {self.space!r} needs every child to be a discrete leaf{' of two options' if binary else ''}"
                    f"; child {key!r} is not"
                )
        return self


AnyNode = DiscreteNode | ContinuousNode | ProductNode
Node = Annotated[AnyNode, Field(discriminator="kind")]
DiscreteNode.model_rebuild()
ProductNode.model_rebuild()


def child_nodes(node: AnyNode) -> list[tuple[str, AnyNode | None]]:
    """``(key, child)`` of a node in order: a discrete node's options (None where parameterless), a product
    node's children, nothing for a continuous node."""
    if isinstance(node, DiscreteNode):
        return list(node.options.items())
    if isinstance(node, ProductNode):
        return list(node.children.items())
    return []


@dataclass(frozen=True)
class NodeInfo:
    """One node in traversal order, with its place in the tree."""

    index: int
    node: AnyNode
    path: str  # e.g. "root.options.kick"
    parent: int | None  # index of the parent node, None for the root
    option: int | None  # index of the parent's option (or, under a product node, child) that leads here
    depth: int
    condition: int | None  # the discrete node whose choice the head also sees (one-hot), None if unconditioned

    @property
    def name(self) -> str:
        assert self.node.name is not None  # filled in by validation
        return self.node.name

    @property
    def kind(self) -> str:
        return self.node.kind

    @property
    def conditioned(self) -> bool:
        """Whether the head also sees a discrete node's choice."""
        return self.condition is not None

    @property
    def has_head(self) -> bool:
        """Discrete and continuous nodes have a head; a product node has none."""
        return not isinstance(self.node, ProductNode)

    @property
    def size(self) -> int:
        """Number of options (discrete), of parameters (continuous) or of children (product)."""
        if isinstance(self.node, ContinuousNode):
            return len(self.node.params)
        return len(child_nodes(self.node))


class ActionTree(BaseModel):
    """A named action tree; ``root`` is its top node."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(min_length=1, description="Name of the tree (usually the task).")
    root: Node
    conditioning: Conditioning = Field("none", description="Default conditioning of every non-root head.")

    @model_validator(mode="before")
    @classmethod
    def _root_defaults_to_action(cls, data: Any) -> Any:
        if isinstance(data, dict) and isinstance(data.get("root"), dict) and "name" not in data["root"]:
            data = {**data, "root": {"name": "action", **data["root"]}}
        return data

    @model_validator(mode="after")
    def _names_are_unique(self) -> ActionTree:
        seen: dict[str, str] = {}
        for info in self.nodes:
            if info.name in seen:
                raise ValueError(
                    f"node name {info.name!r} is used twice, at {seen[info.name]} and at {info.path}; "
                    "node names must be unique (set `name:` on one of them)"
                )
            seen[info.name] = info.path
            if info.node.conditioning == "parent" and info.condition is None:
                raise ValueError(
                    f"{info.path}: `conditioning: parent` needs a discrete node above {info.name!r} whose choice "
                    "the head can see; there is none (only product nodes)"
                )
        return self

    @cached_property
    def nodes(self) -> list[NodeInfo]:
        """All nodes in depth-first pre-order: a parent always comes before its children."""
        out: list[NodeInfo] = []
        default = self.conditioning == "parent"

        def visit(node: AnyNode, path: str, parent: int | None, option: int | None, chooser: int | None):
            wanted = (
                default if node.conditioning is None else node.conditioning == "parent"
            ) and node.kind != "product"
            depth = 0 if parent is None else out[parent].depth + 1
            info = NodeInfo(len(out), node, path, parent, option, depth, chooser if wanted else None)
            out.append(info)
            field = "options" if isinstance(node, DiscreteNode) else "children"
            for i, (key, child) in enumerate(child_nodes(node)):
                if child is not None:  # a product node passes its own nearest discrete ancestor on
                    visit(
                        child,
                        f"{path}.{field}.{key}",
                        info.index,
                        i,
                        info.index if isinstance(node, DiscreteNode) else chooser,
                    )

        visit(self.root, "root", None, None, None)
        return out

    @cached_property
    def node_index(self) -> dict[str, int]:
        """Node name -> index in :attr:`nodes`."""
        return {info.name: info.index for info in self.nodes}

    @property
    def depth(self) -> int:
        """Number of levels (a single node has depth 1)."""
        return 1 + max(info.depth for info in self.nodes)

    @cached_property
    def head_nodes(self) -> list[NodeInfo]:
        """The nodes with a head (all but product nodes), in :attr:`nodes` order."""
        return [info for info in self.nodes if info.has_head]

    def to_space(self) -> gym.Space:
        """The canonical gymnasium space: nested OneOf, a Box per continuous node, Discrete leaves, and a
        Tuple or Dict per product node."""
        return node_space(self.root)

    def to_graph(self) -> nx.DiGraph:
        """A networkx view: one graph node per tree node (kind, size, depth, params), edges labelled
        with the option name (or a product node's child key); parameterless options appear as graph nodes of
        kind ``none``."""
        graph = nx.DiGraph(name=self.name)
        for info in self.nodes:
            node = info.node
            graph.add_node(info.name, kind=node.kind, depth=info.depth, size=info.size, path=info.path)
            if isinstance(node, ContinuousNode):
                graph.nodes[info.name]["params"] = dict(node.params)
                continue
            for key, child in child_nodes(node):
                if child is None and isinstance(node, DiscreteNode) and not node.is_leaf:
                    leaf_id = f"{info.name}.{key}"
                    graph.add_node(
                        leaf_id, kind="none", depth=info.depth + 1, size=0, path=f"{info.path}.options.{key}"
                    )
                    graph.add_edge(info.name, leaf_id, option=key)
                elif child is not None:
                    graph.add_edge(info.name, child.name, option=key)
        return graph

    def to_dict(self) -> dict[str, Any]:
        """A plain dict in the YAML form, loadable again by :func:`load_tree`."""
        data = self.model_dump(mode="json", exclude_defaults=True)
        if data["root"].get("name") == "action":
            del data["root"]["name"]
        _drop_default_names(data["root"])
        return data

    def to_yaml(self) -> str:
        """YAML text, loadable again by :func:`load_tree` to an equal tree."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None)

    def save(self, path: str | Path) -> None:
        """Write the tree as YAML."""
        Path(path).write_text(self.to_yaml())


def _drop_default_names(node: dict[str, Any]) -> None:
    for key, child in {**node.get("options", {}), **node.get("children", {})}.items():
        if child is not None:
            if child.get("name") == key:
                del child["name"]
            _drop_default_names(child)


def node_space(node: AnyNode) -> gym.Space:
    """The canonical gymnasium space of one node and its subtree."""
    if isinstance(node, ContinuousNode):
        return gym.spaces.Box(node.low, node.high, dtype=np.float32)
    if isinstance(node, ProductNode):
        parts = {key: node_space(child) for key, child in node.children.items()}
        if node.space == "multi_discrete":
            # every child is a discrete leaf (the validator saw to it): its size is its number of options
            return gym.spaces.MultiDiscrete([len(child_nodes(child)) for child in node.children.values()])
        if node.space == "multi_binary":
            return gym.spaces.MultiBinary(len(parts))
        return gym.spaces.Dict(parts) if node.space == "dict" else gym.spaces.Tuple(list(parts.values()))
    if node.is_leaf:
        return gym.spaces.Discrete(len(node.options))
    return gym.spaces.OneOf(
        [node_space(c) if c is not None else gym.spaces.Box(0.0, 0.0, (0,), np.float32) for c in node.options.values()]
    )


_KINDS = ("discrete", "continuous", "product")
_EXPECTED_KINDS = "expected 'discrete', 'continuous' or 'product'"


def _tree_location(loc: tuple[int | str, ...]) -> list[str]:
    """Turn a pydantic location into a tree path, dropping the discriminator tags pydantic inserts."""
    out: list[str] = []
    state = "tree_field"
    for part in loc:
        if state == "tag" and part in _KINDS:
            state = "node_field"
            continue
        out.append(str(part))
        if state == "tree_field" and part == "root":
            state = "tag"
        elif state in ("tag", "node_field"):
            state = {"options": "option_key", "children": "option_key", "params": "param_key"}.get(str(part), "rest")
        elif state == "option_key":
            state = "tag"
        elif state == "param_key":
            state = "bounds"
    return out


def _format_errors(error: ValidationError, source: str) -> TreeError:
    lines: list[str] = []
    for e in error.errors():
        loc = _tree_location(e["loc"])
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "union_tag_invalid":
            msg = f"unknown node kind {e['input'].get('kind')!r}; {_EXPECTED_KINDS}"
        elif e["type"] == "union_tag_not_found":
            msg = f"missing 'kind'; {_EXPECTED_KINDS}"
        elif e["type"] == "extra_forbidden":
            msg = f"unknown key {loc[-1]!r}"
        elif e["type"] == "too_short" and loc[-1] in ("options", "params", "children"):
            msg = f"{loc[-1]} must not be empty"
        elif len(loc) >= 3 and loc[-3] == "params":  # an item of a [low, high] pair
            loc, msg = loc[:-1], "expected [low, high]: a list of two finite numbers"
        elif len(loc) >= 2 and loc[-2] == "params" and e["type"] == "tuple_type":
            msg = "expected [low, high]: a list of two finite numbers"
        line = f"  {'.'.join(loc) or 'tree'}: {msg}"
        if line not in lines:
            lines.append(line)
    return TreeError(f"invalid action tree ({source}):\n" + "\n".join(lines))


def load_tree(source: ActionTree | dict[str, Any] | str | Path) -> ActionTree:
    """Load an action tree from an :class:`ActionTree`, a dict, YAML text, a path to a YAML file, or the name
    (or env id) of a bundled tree: ``load_tree("moving")``, ``load_tree("hierac_envs/Moving-v0")``; see
    :func:`hierac.bundled_trees`.

    Raises:
        TreeError: the tree is malformed; the message names each offending path and what was expected.
        FileNotFoundError: ``source`` looks like a path to a file that does not exist.
    """
    if isinstance(source, ActionTree):
        return source
    origin = "dict"
    if isinstance(source, Path) or (
        isinstance(source, str) and "\n" not in source and source.endswith((".yaml", ".yml"))
    ):
        path = Path(source)
        if not path.is_file():
            raise FileNotFoundError(f"action tree file not found: {path} (bundled trees: {', '.join(bundled_trees())})")
        source, origin = path.read_text(), str(path)
    elif isinstance(source, str) and "\n" not in source and (name := bundled_tree_name(source)) is not None:
        source, origin = bundled_tree_text(name), f"bundled tree {name!r}"
    if isinstance(source, str):
        origin = origin if origin != "dict" else "YAML text"
        try:
            source = yaml.safe_load(source)
        except yaml.YAMLError as exc:
            raise TreeError(f"invalid action tree ({origin}): not valid YAML: {exc}") from None
    if not isinstance(source, dict):
        raise TreeError(
            f"invalid action tree ({origin}): expected a mapping with 'name' and 'root', a path to a .yaml file, "
            f"or the name of a bundled tree ({', '.join(bundled_trees())}); got {type(source).__name__}"
        )
    try:
        return ActionTree.model_validate(source)
    except ValidationError as exc:
        raise _format_errors(exc, origin) from None


def warn_unmarked_full_turns(tree: ActionTree) -> None:
    """Warn (:class:`SeamWarning`) for each parameter whose bounds span one full turn and that the tree marks
    neither ``periodic`` nor ``not_periodic``: near the seam its Gaussian's greedy action points the wrong way."""
    for info in tree.nodes:
        if isinstance(info.node, ContinuousNode):
            for name in info.node.unmarked_full_turns:
                low, high = info.node.params[name]
                warnings.warn(
                    f"{info.path}.params.{name}: bounds [{low:g}, {high:g}] span one full turn but the parameter is "
                    f"not marked periodic; add `periodic: [{name}]` to the node for a seamless von Mises head "
                    f"(or `not_periodic: [{name}]` to keep the Gaussian)",
                    SeamWarning,
                    stacklevel=3,
                )
