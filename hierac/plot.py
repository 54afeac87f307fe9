"""Pictures of runs and of action trees: learning curves over seeds, a tree drawing, and its text form.

Drawing needs matplotlib (``pip install 'hierac[plot]'``); it is imported only when a picture is made, and
only through ``matplotlib.figure.Figure`` on the Agg canvas, so no global pyplot state or GUI backend is
touched. :func:`format_tree` is plain text and needs nothing.
"""

from __future__ import annotations

import math
import re
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import networkx as nx
import numpy as np

from hierac.errors import MissingDependency
from hierac.runs import read_metrics
from hierac.tree import ActionTree, ContinuousNode, DiscreteNode, NodeInfo, ProductNode, child_nodes, load_tree

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

KIND_COLOURS = {"discrete": "#dbe8f6", "continuous": "#fde3c8", "product": "#dcf0d8", "none": "#eeeeee"}
KIND_EDGES = {"discrete": "#3a6ea5", "continuous": "#c8732a", "product": "#3f8a3a", "none": "#999999"}
_SEED_SUFFIX = re.compile(r"[_\-.]?seed[_\-]?\d+$")


def _figure(width: float, height: float) -> Figure:
    """A matplotlib figure on the Agg canvas (no pyplot, no GUI)."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise MissingDependency("drawing needs matplotlib: pip install 'hierac[plot]'") from None
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


# learning curves


def run_label(run_dir: str | Path) -> str:
    """The curve a run belongs to: its folder name without a trailing ``_seed<N>`` (``runs/moving_seed3`` ->
    ``moving``), or the parent folder's name for a folder named only ``seed<N>`` (``runs/moving/seed3``)."""
    path = Path(run_dir)
    if path.name == "metrics.csv":
        path = path.parent
    path = path.resolve()
    stem = _SEED_SUFFIX.sub("", path.name)
    return stem if stem else path.parent.name


def _metrics_rows(run_dir: str | Path) -> list[dict[str, float]]:
    path = Path(run_dir)
    csv_path = path if path.suffix == ".csv" else path / "metrics.csv"
    if not csv_path.is_file():
        raise FileNotFoundError(f"no metrics.csv in {path}: expected a run folder written by `hierac train`")
    rows = read_metrics(csv_path)
    if rows and "steps" not in rows[0]:
        raise ValueError(f"{csv_path} has no 'steps' column; columns: {sorted(rows[0])}")
    return rows


def _curve(rows: list[dict[str, float]], key: str) -> tuple[np.ndarray, np.ndarray]:
    """(steps, values) of one metric, rows where it is NaN (no episode finished yet) or absent dropped."""
    steps = np.array([r["steps"] for r in rows], dtype=float)
    values = np.array([r.get(key, np.nan) for r in rows], dtype=float)
    keep = ~np.isnan(values)
    return steps[keep], values[keep]


def aggregate(curves: Sequence[tuple[np.ndarray, np.ndarray]]) -> dict[str, np.ndarray]:
    """Mean, min and max over runs on the union of their steps; each run counts only within its own range
    (linear interpolation between its points), so a seed that stopped early does not drag the others.

    Returns:
        ``steps``, ``mean``, ``low``, ``high`` and ``n`` (runs covering each step), all of one length.
    """
    curves = [(s, v) for s, v in curves if len(s)]
    if not curves:
        empty = np.zeros(0)
        return {"steps": empty, "mean": empty, "low": empty, "high": empty, "n": empty}
    grid = np.unique(np.concatenate([s for s, _ in curves]))
    table = np.full((len(curves), len(grid)), np.nan)  # (runs, steps)
    for i, (s, v) in enumerate(curves):
        inside = (grid >= s[0]) & (grid <= s[-1])
        table[i, inside] = np.interp(grid[inside], s, v)
    covered = ~np.isnan(table)
    n = covered.sum(axis=0)  # >= 1 everywhere: every grid point is some run's own step
    filled = np.where(covered, table, 0.0)
    return {
        "steps": grid,
        "mean": filled.sum(axis=0) / n,
        "low": np.where(covered, table, np.inf).min(axis=0),
        "high": np.where(covered, table, -np.inf).max(axis=0),
        "n": n,
    }


def group_runs(
    run_dirs: Sequence[str | Path], labels: Sequence[str] | None = None
) -> dict[str, list[list[dict[str, float]]]]:
    """The runs' metrics rows by curve label (``labels``, one per run, or :func:`run_label`), in order."""
    if labels is not None and len(labels) != len(run_dirs):
        raise ValueError(f"{len(labels)} labels for {len(run_dirs)} runs; give one label per run")
    groups: dict[str, list[list[dict[str, float]]]] = {}
    for i, run in enumerate(run_dirs):
        label = labels[i] if labels is not None else run_label(run)
        groups.setdefault(label, []).append(_metrics_rows(run))
    return groups


def plot_runs(run_dirs: Sequence[str | Path], out_png: str | Path, labels: Sequence[str] | None = None) -> Path:
    """Learning curves of runs: success rate and mean episode return against env steps, one curve per label.

    Runs with the same label (by default :func:`run_label`, so the seeds of one config) become one curve: the
    mean over them, with a band from their minimum to their maximum.

    Args:
        run_dirs: run folders (or their ``metrics.csv`` files), each with ``steps``, ``success_rate`` and
            ``return_mean`` columns.
        out_png: the PNG to write (its folder is created).
        labels: one label per run, instead of the folder-derived ones.

    Returns:
        The path written.

    Raises:
        FileNotFoundError: a run has no ``metrics.csv``.
        MissingDependency: matplotlib is not installed.
    """
    if not run_dirs:
        raise ValueError("no runs to plot: give at least one run folder")
    return plot_groups(group_runs(run_dirs, labels), out_png)


def plot_groups(groups: dict[str, list[list[dict[str, float]]]], out_png: str | Path, title: str = "") -> Path:
    """Draw curves from metrics rows grouped by label (each group: one list of rows per seed); see
    :func:`plot_runs`. The results table uses this with its cells' curves."""
    fig = _figure(11, 4.2)
    from matplotlib.ticker import EngFormatter, PercentFormatter

    ax_success, ax_return = fig.subplots(1, 2)
    panels = (
        (ax_success, "success_rate", "success rate (last 100 episodes)"),
        (ax_return, "return_mean", "episode return (mean of last 100)"),
    )
    for index, (label, runs) in enumerate(groups.items()):
        colour = f"C{index % 10}"
        legend = f"{label} ({len(runs)} seeds)" if len(runs) > 1 else label
        for ax, key, _ in panels:
            _draw_band(ax, aggregate([_curve(rows, key) for rows in runs]), colour, legend)
    for ax, key, axis_label in panels:
        ax.set_xlabel("env steps")
        ax.set_ylabel(axis_label)
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))
        ax.grid(alpha=0.3)
        if not ax.lines:
            ax.text(0.5, 0.5, f"no {key} yet", ha="center", va="center", transform=ax.transAxes, color="grey")
    ax_success.yaxis.set_major_formatter(PercentFormatter(1.0))
    ax_success.set_ylim(-0.03, 1.03)
    handles = ax_return.lines or ax_success.lines
    columns = min(2 if max(map(len, groups)) > 30 else 4, len(groups))  # long labels: two per row
    fig.legend(handles=handles, loc="outside lower center", ncols=columns, frameon=False)
    note = "mean over seeds; band: min to max" if any(len(r) > 1 for r in groups.values()) else ""
    fig.suptitle(" — ".join(part for part in (title, note) if part))
    return _save(fig, out_png)


def plot_trials(trials: Sequence[tuple[int, float, str]], out_png: str | Path, metric: str, title: str = "") -> Path:
    """A tuning study's trials: ``(number, value, state)`` with state ``complete`` (the score) or ``pruned``
    (its last reported training value), and the best score so far."""
    fig = _figure(7, 3.5)
    ax = fig.add_subplot()
    for state, marker, colour in (("complete", "o", "tab:blue"), ("pruned", "x", "tab:grey")):
        points = [(n, v) for n, v, s in trials if s == state]
        if points:
            ax.scatter(*zip(*points), marker=marker, color=colour, label=f"{state} ({len(points)})")
    done = sorted((n, v) for n, v, s in trials if s == "complete")
    if done:
        ax.step([n for n, _ in done], np.maximum.accumulate([v for _, v in done]), where="post", color="tab:orange",
                label="best so far")  # fmt: skip
    ax.set(xlabel="trial", ylabel=metric, title=title)
    if trials:
        ax.legend(loc="best", fontsize="small")
    ax.grid(alpha=0.3)
    return _save(fig, out_png)


def plot_panels(
    panels: dict[str, dict[str, list[list[dict[str, float]]]]], out_png: str | Path, targets: dict[str, float]
) -> Path:
    """Training success against env steps, one panel per key of ``panels`` (a task) with its curves grouped
    by label as in :func:`plot_groups`, and a dashed line at the panel's ``targets`` rate (a fraction)."""
    columns = min(4, len(panels))
    rows = math.ceil(len(panels) / columns)
    fig = _figure(3.6 * columns, 2.8 * rows + 0.6)
    from matplotlib.ticker import EngFormatter, PercentFormatter

    axes = np.atleast_1d(fig.subplots(rows, columns, squeeze=False)).ravel()
    labels = list(dict.fromkeys(label for groups in panels.values() for label in groups))
    for ax, (panel, groups) in zip(axes, panels.items()):
        for label, runs in groups.items():
            curve = aggregate([_curve(rows, "success_rate") for rows in runs])
            _draw_band(ax, curve, f"C{labels.index(label) % 10}", label)
        ax.axhline(targets[panel], color="grey", linestyle="--", linewidth=1)
        ax.set_title(panel, fontsize=10)
        ax.set_ylim(-0.03, 1.03)
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))
        ax.yaxis.set_major_formatter(PercentFormatter(1.0))
        ax.grid(alpha=0.3)
    for ax in axes[len(panels) :]:
        ax.set_visible(False)
    handles: dict[str, Any] = {}  # one line per label, from whichever panel has it
    for ax in axes:
        for line in ax.lines:
            handles.setdefault(line.get_label(), line)
    fig.legend(
        handles=[handles[label] for label in labels if label in handles],
        loc="outside lower center",
        ncols=min(4, len(labels)),
        frameon=False,
    )
    fig.suptitle("training success (last 100 episodes), mean over seeds\nband: min to max; dashed: target", fontsize=9)
    return _save(fig, out_png)


def _draw_band(ax: Axes, curve: dict[str, np.ndarray], colour: str, label: str) -> None:
    if not len(curve["steps"]):
        return
    ax.plot(curve["steps"], curve["mean"], color=colour, label=label, linewidth=1.8)
    if (curve["n"] > 1).any():
        ax.fill_between(curve["steps"], curve["low"], curve["high"], color=colour, alpha=0.2, linewidth=0)


def _save(fig: Figure, out_png: str | Path) -> Path:
    path = Path(out_png)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path


# action trees


def _param(node: ContinuousNode, name: str) -> str:
    """A parameter as ``name [low, high]``, with ``periodic`` where it is drawn from a von Mises head."""
    low, high = node.params[name]
    return f"{name} [{low:g}, {high:g}]" + (" periodic" if name in node.periodic else "")


def _kind(info: NodeInfo) -> str:
    node = info.node
    kind = "discrete leaf" if isinstance(node, DiscreteNode) and node.is_leaf else info.kind
    if isinstance(node, ProductNode):
        kind = f"product, all {info.size} act ({node.space})"
    return kind + (", conditioned on parent" if info.conditioned else "")


def format_tree(tree: ActionTree | dict | str | Path) -> str:
    """The tree as indented text, like the ``tree`` command, with each node's kind and each parameter's bounds.

    Example (``action_trees/moving.yaml``)::

        moving: 2 levels, 3 heads
        action: discrete
        ├── accelerate: continuous
        │   └── power [0, 1]
        ├── turn: continuous
        │   └── direction [-1, 1]
        └── brake: no parameters
    """
    tree = load_tree(tree)
    lines = [
        f"{tree.name}: {tree.depth} levels, {len(tree.head_nodes)} heads",
        f"{tree.nodes[0].name}: {_kind(tree.nodes[0])}",
    ]
    _format_children(tree, tree.nodes[0], "", lines)
    return "\n".join(lines)


def _format_children(tree: ActionTree, info: NodeInfo, prefix: str, lines: list[str]) -> None:
    node = info.node
    if isinstance(node, ContinuousNode):
        items: list[tuple[str, NodeInfo | None]] = [(_param(node, k), None) for k in node.params]
    elif isinstance(node, DiscreteNode) and node.is_leaf:
        items = [(key, None) for key in node.options]
    else:
        items = []
        for key, child in child_nodes(node):
            if child is None:
                items.append((f"{key}: no parameters", None))
            else:
                child_info = tree.nodes[tree.node_index[cast(str, child.name)]]  # validation names every node
                name = key if child_info.name == key else f"{key} -> {child_info.name}"
                items.append((f"{name}: {_kind(child_info)}", child_info))
    for i, (text, sub) in enumerate(items):
        last = i == len(items) - 1
        lines.append(f"{prefix}{'└── ' if last else '├── '}{text}")
        if sub is not None:
            _format_children(tree, sub, prefix + ("    " if last else "│   "), lines)


def _node_label(tree: ActionTree, graph_node: str, data: dict[str, Any]) -> str:
    if data["kind"] == "none":
        return "no parameters"
    info = tree.nodes[tree.node_index[graph_node]]
    lines = [info.name, _kind(info).replace(", ", "\n")]
    node = info.node
    if isinstance(node, ContinuousNode):
        lines += [_param(node, k) for k in node.params]
    elif isinstance(node, DiscreteNode) and node.is_leaf:
        lines += textwrap.wrap(" | ".join(node.options), 24)
    return "\n".join(lines)


def tree_positions(tree: ActionTree) -> dict[str, tuple[float, float]]:
    """Top-down layout of :meth:`ActionTree.to_graph`: y = -depth; leaves one unit apart in pre-order, a
    parent centred over its first and last child. Needs no graphviz."""
    graph = tree.to_graph()
    pos: dict[str, tuple[float, float]] = {}
    next_x = 0.0

    def place(node: str) -> float:
        nonlocal next_x
        children = list(graph.successors(node))
        if children:
            xs = [place(child) for child in children]
            x = (xs[0] + xs[-1]) / 2
        else:
            x, next_x = next_x, next_x + 1.0
        pos[node] = (x, -float(graph.nodes[node]["depth"]))
        return x

    place(tree.nodes[0].name)
    return pos


def draw_tree(tree: ActionTree | dict | str | Path, out_png: str | Path) -> Path:
    """Draw an action tree top-down to a PNG: boxes with each node's name, kind and parameter bounds, small
    boxes for parameterless options, edges labelled with option names.

    Returns:
        The path written.

    Raises:
        MissingDependency: matplotlib is not installed.
    """
    tree = load_tree(tree)
    graph = tree.to_graph()
    pos = tree_positions(tree)
    labels = {n: _node_label(tree, n, d) for n, d in graph.nodes(data=True)}
    n_leaves = sum(1 for n in graph if graph.out_degree(n) == 0)
    longest = max(len(line) for label in labels.values() for line in label.splitlines())
    tallest = max(label.count("\n") + 1 for label in labels.values())
    levels = 1 + max(depth for _, depth in graph.nodes(data="depth"))
    leaf_width = max(1.6, 0.085 * longest + 0.4)  # inches per leaf, to fit the widest box at 9 pt
    fig = _figure(max(4.0, leaf_width * n_leaves), levels * (0.18 * tallest + 1.1) + 0.5)
    ax = fig.add_subplot()
    ax.set_axis_off()
    ax.set_xlim(-0.5, n_leaves - 0.5)
    ax.set_ylim(-(levels - 1) - 0.5, 0.5)
    nx.draw_networkx_edges(graph, pos, ax=ax, arrows=False, edge_color="#888888", width=1.2)
    edge_text = nx.draw_networkx_edge_labels(
        graph,
        pos,
        ax=ax,
        edge_labels=nx.get_edge_attributes(graph, "option"),
        rotate=False,
        font_size=8,
        font_color="#333333",
        bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none"},
    )
    for text in edge_text.values():
        text.set_zorder(4)
    for node, data in graph.nodes(data=True):
        kind = data["kind"]
        ax.text(
            *pos[node],
            labels[node],
            ha="center",
            va="center",
            zorder=3,
            fontsize=7 if kind == "none" else 9,
            color="#555555" if kind == "none" else "black",
            bbox={"boxstyle": "round,pad=0.4", "fc": KIND_COLOURS[kind], "ec": KIND_EDGES[kind]},
        )
    ax.set_title(f"action tree {tree.name!r}: {tree.depth} levels, {len(tree.head_nodes)} heads", fontsize=10)
    return _save(fig, out_png)
