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

import torch
import yaml
from pydantic import BaseModel

from hierac.agent import atomic_save
from hierac.tree import ActionTree, load_tree

CHECKPOINT = "checkpoint.pt"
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

    def save_checkpoint(self, state: dict[str, Any]) -> None:
        atomic_save(state, self.checkpoint)

    def load_checkpoint(self) -> dict[str, Any]:
        """The last checkpoint (``weights_only=True``); stale temporary files of a killed write are removed."""
        for stale in self.path.glob(f".{CHECKPOINT}.*.tmp"):
            stale.unlink()
        if not self.checkpoint.is_file():
            raise FileNotFoundError(f"{self.path} has no {CHECKPOINT} to resume from")
        return torch.load(self.checkpoint, weights_only=True, map_location="cpu")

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
