"""Action masks in the ecosystem's conventions, read into one ``(n_envs, n_mask)`` bool row per env.

A mask row holds every discrete node's options, concatenated in tree order (:attr:`Layout.mask_slices`); True
where the option may be chosen. An env may give masks in any of these conventions (several at once too):

1. ``info["action_masks"] = {node_name: bool[k]}`` per discrete node (hierac's own), or a flat ``bool[n_mask]``;
2. an env method ``action_masks()`` returning the same (sb3-contrib MaskablePPO's convention, found through
   wrappers and vector envs with ``has_wrapper_attr``/``call``);
3. a ``Dict`` observation with an ``"action_mask"`` entry, flat (PettingZoo's classic envs; the policy sees the
   rest of the observation, see :mod:`hierac.observations`);
4. ``info["action_mask"]``, flat (Gymnasium's Taxi).

The flat form is MultiDiscrete's concatenated one, and for a tree with one discrete node (a flat discrete root)
simply that node's mask. No convention wins over another: an option is allowed only where every mask the env
gives allows it, so an option masked in any of them is never taken. A mask of the wrong shape, or one that
leaves no option open at a node on the reachable part of the tree, raises :class:`ActionMaskError` naming the
node, the step and the env index (never a NaN later). Masks of a node that no allowed path reaches may be all
False. This module knows nothing of torch.
"""

from __future__ import annotations

from typing import Any, Protocol, cast

import numpy as np
from gymnasium.vector import VectorEnv

from hierac.errors import ActionMaskError
from hierac.observations import MASK_KEY
from hierac.spaces import Layout

METHOD = "action_masks"
INFO_KEYS = ("action_masks", "_action_masks", "action_mask", "_action_mask")  # what read_masks reads from info


class _Calls(Protocol):
    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]: ...


def call_envs(envs: VectorEnv, name: str, *args: Any) -> tuple[Any, ...]:
    """``envs.call(name, *args)``: every env's method ``name`` (or attribute), one per env. gymnasium's sync and
    async vector envs have ``call``, the ``VectorEnv`` base class has not: AttributeError for one without it."""
    return cast(_Calls, envs).call(name, *args)


def env_has_mask_method(envs: VectorEnv) -> bool:
    """Whether the envs of a vector env have an ``action_masks()`` method (through their wrappers)."""
    try:
        return all(call_envs(envs, "has_wrapper_attr", METHOD))
    except AttributeError:  # a vector env without call(): no method convention
        return False


def read_masks(
    layout: Layout,
    info: dict[str, Any],
    n_envs: int,
    step: int | None = None,
    obs: Any = None,
    method: tuple[Any, ...] | None = None,
) -> np.ndarray | None:
    """The masks in force for a vector env's next action: every convention the env gives, intersected.

    Args:
        layout: the tree's layout.
        info: the vector env's info dict of the last ``reset``/``step``.
        n_envs: number of envs.
        step: the env step, for messages.
        obs: the raw (batched) observation; a dict with ``"action_mask"`` gives a mask.
        method: the per-env results of ``action_masks()``, if the env has the method.

    Returns:
        ``(n_envs, n_mask)`` bool, or None when the env gives no mask.

    Raises:
        ActionMaskError: a mask of the wrong shape, naming an unknown node, or leaving no option at a node.
    """
    masks = np.ones((n_envs, layout.n_mask), dtype=bool)
    sources: list[str] = []
    where = "" if step is None else f" at step {step}"
    given = info.get("action_masks")
    if given is not None and len(given):
        present = np.asarray(info.get("_action_masks", np.ones(n_envs, dtype=bool)), dtype=bool)
        _apply(layout, masks, given, present, "info['action_masks']", where)
        sources.append("info['action_masks']")
    if method is not None:
        for i, value in enumerate(method):
            one = np.zeros(n_envs, dtype=bool)
            one[i] = True
            _apply(layout, masks, _batch_of_one(value, n_envs, i), one, f"env {i}'s action_masks()", where)
        sources.append("action_masks()")
    if isinstance(obs, dict) and MASK_KEY in obs:
        _apply(layout, masks, obs[MASK_KEY], np.ones(n_envs, dtype=bool), "observation['action_mask']", where)
        sources.append("observation['action_mask']")
    if info.get("action_mask") is not None:
        present = np.asarray(info.get("_action_mask", np.ones(n_envs, dtype=bool)), dtype=bool)
        _apply(layout, masks, info["action_mask"], present, "info['action_mask']", where)
        sources.append("info['action_mask']")
    if not sources:
        return None
    _check_open(layout, masks, " and ".join(sources), where)
    return masks


def _batch_of_one(value: Any, n_envs: int, i: int) -> Any:
    """One env's mask (a dict per node or a flat row) placed at row ``i`` of an all-True batch."""
    if isinstance(value, dict):
        return {name: _row_at(v, n_envs, i) for name, v in value.items()}
    return _row_at(value, n_envs, i)


def _row_at(value: Any, n_envs: int, i: int) -> np.ndarray:
    row = np.asarray(value, dtype=bool).ravel()
    out = np.ones((n_envs, row.size), dtype=bool)
    out[i] = row
    return out


def _apply(layout: Layout, masks: np.ndarray, given: Any, present: np.ndarray, source: str, where: str) -> None:
    """AND one convention's masks (a dict per node, or flat rows) into ``masks`` for the envs ``present``."""
    n_envs = masks.shape[0]
    if not isinstance(given, dict):
        per_node = ", ".join(f"{name} {sl.stop - sl.start}" for name, sl in layout.mask_slices.items())
        needs = (
            f"tree {layout.tree.name!r} needs {layout.n_mask}: every discrete node's options in tree order ({per_node})"
        )
        masks[present] &= _rows(given, n_envs, layout.n_mask, f"{source}{where}", present, needs)[present]
        return
    for name, node_value in given.items():
        if name.startswith("_"):
            continue
        if name not in layout.mask_slices:
            raise ActionMaskError(
                f"{source}{where} names {name!r}, which is not a discrete node of tree {layout.tree.name!r} "
                f"(discrete nodes: {sorted(layout.mask_slices)})"
            )
        sl = layout.mask_slices[name]
        size = sl.stop - sl.start
        node_present = present & np.asarray(given.get(f"_{name}", np.ones(n_envs, dtype=bool)), dtype=bool)
        value = _rows(
            node_value, n_envs, size, f"{source}[{name!r}]{where}", node_present, f"node {name!r} has {size} options"
        )
        masks[node_present, sl] &= value[node_present]


def _rows(given: Any, n_envs: int, size: int, what: str, present: np.ndarray, needs: str) -> np.ndarray:
    """``given`` as ``(n_envs, size)`` bool (rows of envs not ``present`` all True), or an error saying what it
    is and what was expected."""
    value = np.asarray(given)
    if value.dtype == object and value.shape == (n_envs,):
        # a vector env keeps per-env lists or tuples as objects, one per env (0 where an env sent none)
        rows = [np.asarray(row, dtype=bool).ravel() if ok else np.ones(size, bool) for row, ok in zip(value, present)]
        if wrong := [i for i, row in enumerate(rows) if row.size != size]:
            raise ActionMaskError(f"{what} has {rows[wrong[0]].size} entries in env {wrong[0]}; {needs}")
        return np.stack(rows)
    if value.size != n_envs * size:
        per_env = value.size / n_envs
        raise ActionMaskError(
            f"{what} has {per_env:g} entries per env (shape {value.shape}, envs {np.flatnonzero(present).tolist()}); "
            f"{needs}"
        )
    return value.astype(bool).reshape(n_envs, size)


def _check_open(layout: Layout, masks: np.ndarray, sources: str, where: str) -> None:
    """Every node that an allowed path reaches must keep at least one option open."""
    reachable = {0: np.ones(masks.shape[0], dtype=bool)}
    for info in layout.nodes:
        if info.index not in reachable:  # a parameterless option's subtree, or one no allowed path reaches
            continue
        here = reachable[info.index]
        children = layout.children.get(info.index, [])
        if info.name not in layout.mask_slices:  # a product node: all its children act
            reachable.update({child: here for child in cast("list[int]", children)})  # every child is a node
            continue
        allowed = masks[:, layout.mask_slices[info.name]]
        closed = here & ~allowed.any(axis=1)
        if closed.any():
            raise ActionMaskError(
                f"the action mask of node {info.name!r} ({info.path}) of tree {layout.tree.name!r}{where} masks out "
                f"every option in env {np.flatnonzero(closed).tolist()} (from {sources}); an env must leave at "
                "least one option open wherever the policy can choose"
            )
        for option, child in enumerate(children):
            if child is not None:
                reachable[child] = here & allowed[:, option]
