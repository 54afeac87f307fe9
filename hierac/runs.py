"""Run folders: the tree, the resolved config, run metadata, ``metrics.csv`` and checkpoints of one run.

::

    runs/<name>/
        tree.yaml         the action tree
        config.yaml       the resolved config (every field)
        run.json          env, algo, seed, total_steps
        metrics.csv       one row per update
        checkpoint.pt     written atomically every K updates and at the end (resume from it)
        agent.pt          the final agent (hierac.load_agent)
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel

from hierac.agent import atomic_save, load_state
from hierac.errors import ResumeMismatch
from hierac.tree import ActionTree, load_tree

CHECKPOINT = "checkpoint.pt"
CHECKPOINT_FORMAT = "hierac-checkpoint/1"
AGENT = "agent.pt"


class RunFolder:
    """One run's folder on disk."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    @property
    def checkpoint(self) -> Path:
        return self.path / CHECKPOINT

    @property
    def agent(self) -> Path:
        return self.path / AGENT

    @property
    def metrics(self) -> Path:
        return self.path / "metrics.csv"

    def create(self, tree: ActionTree, config: BaseModel, meta: dict[str, Any]) -> None:
        """Write the run's description; refuses a folder that already holds a run (resume it instead)."""
        if (self.path / "run.json").exists():
            raise FileExistsError(f"{self.path} already holds a run; resume it or choose another folder")
        self.path.mkdir(parents=True, exist_ok=True)
        tree.save(self.path / "tree.yaml")
        (self.path / "config.yaml").write_text(yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False))
        (self.path / "run.json").write_text(json.dumps(meta, indent=2) + "\n")

    def read(self) -> tuple[ActionTree, dict[str, Any], dict[str, Any]]:
        """The tree, config dict and metadata of an existing run."""
        if not (self.path / "run.json").is_file():
            raise FileNotFoundError(f"{self.path} is not a hierac run folder (no run.json)")
        meta = json.loads((self.path / "run.json").read_text())
        config = yaml.safe_load((self.path / "config.yaml").read_text())
        return load_tree(self.path / "tree.yaml"), config, meta

    def check_resumable(self, tree: ActionTree, config: BaseModel, env: str) -> None:
        """Refuse to continue this run with another tree, config or env than it was started with.

        Raises:
            ResumeMismatch: naming each difference, the run's value and the given one.
        """
        saved_tree, saved_config, meta = self.read()
        given = config.model_dump(mode="json")
        saved = type(config).model_validate(saved_config).model_dump(mode="json")  # defaults filled in, as given
        differences = [f"config {key}: {saved.get(key)!r} in the run, {given.get(key)!r} given"
                       for key in given if saved.get(key) != given.get(key)]  # fmt: skip
        differences += tree_differences(saved_tree, tree)
        if meta.get("env") != env:
            differences.append(f"env: {meta.get('env')!r} in the run, {env!r} given")
        if differences:
            raise ResumeMismatch(
                f"cannot resume {self.path} with other settings than it was started with (drop the arguments to "
                "use the run's own, or start a new run):\n" + "\n".join(f"  {d}" for d in differences)
            )

    def save_checkpoint(self, state: dict[str, Any]) -> None:
        atomic_save(state, self.checkpoint)

    def load_checkpoint(self) -> dict[str, Any]:
        """The last checkpoint (``weights_only=True``); stale temporary files of a killed write are removed."""
        for stale in self.path.glob(f".{CHECKPOINT}.*.tmp"):
            stale.unlink()
        if not self.checkpoint.is_file():
            raise FileNotFoundError(f"{self.path} has no {CHECKPOINT} to resume from")
        return load_state(self.checkpoint, CHECKPOINT_FORMAT, "hierac training checkpoint")

    def append_metrics(self, metrics: dict[str, Any]) -> None:
        """One CSV row; the first row's keys are the header."""
        new = not self.metrics.exists()
        with self.metrics.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(metrics), extrasaction="ignore")
            if new:
                writer.writeheader()
            writer.writerow({k: _csv_value(v) for k, v in metrics.items()})

    def truncate_metrics(self, last_update: int) -> None:
        """Drop rows written after the checkpoint being resumed (they will be written again)."""
        if not self.metrics.exists():
            return
        with self.metrics.open(newline="") as f:
            rows = list(csv.DictReader(f))
        if not rows:
            return
        fields = list(rows[0])
        with self.metrics.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=fields)
            writer.writeheader()
            writer.writerows(r for r in rows if int(r["update"]) <= last_update)


def _own_fields(node: dict[str, Any]) -> dict[str, Any]:
    """A dumped node without its subtrees: a mapping of child nodes becomes the list of its keys."""
    is_children = lambda v: isinstance(v, dict) and all(c is None or isinstance(c, dict) for c in v.values())  # noqa: E731
    return {key: list(value) if is_children(value) else value for key, value in node.items()}


def tree_differences(saved: ActionTree, given: ActionTree) -> list[str]:
    """Each place where ``given`` differs from ``saved``: the tree's own fields, then each node by its path."""
    out = [f"tree {key}: {getattr(saved, key)!r} in the run, {getattr(given, key)!r} given"
           for key in ("name", "conditioning") if getattr(saved, key) != getattr(given, key)]  # fmt: skip
    nodes = [{info.path: _own_fields(info.node.model_dump(mode="json")) for info in t.nodes} for t in (saved, given)]
    for path in dict.fromkeys([*nodes[0], *nodes[1]]):
        if nodes[0].get(path) != nodes[1].get(path):
            out.append(f"tree node at {path}: {nodes[0].get(path)} in the run, {nodes[1].get(path)} given")
    return out


def _csv_value(value: Any) -> Any:
    if isinstance(value, float) and math.isnan(value):
        return ""
    return value


def read_metrics(path: str | Path) -> list[dict[str, float]]:
    """Rows of a run's ``metrics.csv`` as floats (NaN where empty); ``path`` is the run folder or the file."""
    path = Path(path)
    if path.is_dir():
        path = path / "metrics.csv"
    with path.open(newline="") as f:
        return [{k: float(v) if v != "" else math.nan for k, v in row.items()} for row in csv.DictReader(f)]
