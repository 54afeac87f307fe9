"""The shape of the package: where exceptions are defined and what shared network pieces live where."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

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
