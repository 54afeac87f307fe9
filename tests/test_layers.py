"""The shape of the package: where exceptions are defined and what shared network pieces live where."""

from __future__ import annotations

import importlib
import inspect
import os
import pkgutil
import subprocess
import sys

import pytest

import hierac
import hierac.errors


def _modules() -> list[str]:
    return [
        info.name
        for info in pkgutil.walk_packages(hierac.__path__, "hierac.")
        if info.name not in ("hierac.__main__", "hierac.errors")
    ]


def test_every_exception_is_defined_in_the_errors_module():
    stray = []
    for name in _modules():
        module = importlib.import_module(name)
        for attr, value in vars(module).items():
            if inspect.isclass(value) and issubclass(value, BaseException) and value.__module__ == name:
                stray.append(f"{name}.{attr}")
    assert stray == [], f"exceptions defined outside hierac.errors: {stray}"


def test_public_exceptions_are_exported():
    defined = {n for n, v in vars(hierac.errors).items() if inspect.isclass(v) and issubclass(v, BaseException)}
    assert defined - set(hierac.__all__) == {"UsageError", "CellsFailed"}  # the CLI's and the cell runner's


def test_the_lazy_exports_are_the_public_names():
    assert set(hierac._WHERE) == set(hierac.__all__)
    with pytest.raises(AttributeError, match="no attribute 'trian'"):
        hierac.trian  # noqa: B018


def _fresh(code: str) -> str:
    """What ``code`` prints in a fresh interpreter (nothing imported yet) on this test's path."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout


def test_trees_and_envs_import_without_torch_or_the_trainers():
    make = "gymnasium.make('hierac_envs/Moving-v0')"
    out = _fresh(f"import sys, gymnasium, hierac.tree, hierac_envs; {make}; print('torch' in sys.modules)")
    assert out.strip() == "False"


def test_the_hppo_trainer_imports_no_baseline():
    out = _fresh("import sys, hierac.trainer; print(sorted(m for m in sys.modules if 'baselines' in m))")
    assert out.strip() == "[]"


def test_train_is_the_function_whatever_was_imported_first():
    out = _fresh("import hierac.trainer, hierac.agent, hierac; print(hierac.train.__module__)")
    assert out.strip() == "hierac.api"
