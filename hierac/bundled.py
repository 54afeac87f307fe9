"""The action trees bundled with hierac, one per task of ``hierac_envs``, found by name or by env id::

    hierac.load_tree("moving")                    # the bundled tree named moving
    hierac.load_tree("hierac_envs/Moving-v0")     # the bundled tree of that env
    hierac.bundled_trees()                        # ["catching_point", "chase_attack", ...]

In the repo, ``action_trees/`` is their source; the wheel ships that folder as ``hierac/action_trees``
(a package-dir mapping in pyproject.toml), read here through ``importlib.resources``, so an installed
hierac needs no clone. This module knows nothing of torch.
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

SUFFIX = ".yaml"


def _folder() -> Traversable:
    """``hierac/action_trees`` in an installed wheel; the repo's ``action_trees/`` in a source checkout
    (editable installs included), which the wheel is built from."""
    installed = resources.files("hierac") / "action_trees"
    if installed.is_dir():
        return installed
    return Path(__file__).resolve().parents[1] / "action_trees"


def bundled_trees() -> list[str]:
    """Names of the bundled trees (their file names without ``.yaml``), sorted."""
    return sorted(entry.name.removesuffix(SUFFIX) for entry in _folder().iterdir() if entry.name.endswith(SUFFIX))


def _key(name: str) -> str:
    """``Football3Level`` and ``football_3level`` alike: lower case, letters and digits only."""
    return re.sub(r"[^a-z0-9]", "", name.lower())


def bundled_tree_name(name_or_env_id: str) -> str | None:
    """The bundled tree a name or env id refers to, or None.

    A tree name (``"moving"``) is itself; an env id (``"hierac_envs/Moving-v0"``) refers to the tree whose
    file name is the env's name without namespace and version, ignoring case and underscores.
    """
    names = bundled_trees()
    if name_or_env_id in names:
        return name_or_env_id
    env_name = re.sub(r"-v\d+$", "", name_or_env_id.rsplit(":", 1)[-1].rsplit("/", 1)[-1])
    matches = [name for name in names if _key(name) == _key(env_name)]
    return matches[0] if matches else None


def bundled_tree_text(name: str) -> str:
    """The YAML text of the bundled tree ``name`` (one of :func:`bundled_trees`)."""
    if name not in bundled_trees():
        raise FileNotFoundError(f"no bundled action tree {name!r}; bundled: {', '.join(bundled_trees())}")
    return (_folder() / f"{name}{SUFFIX}").read_text()
