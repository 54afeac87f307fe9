"""Every exception (and warning) hierac raises on purpose, in one place; the public ones are re-exported by
:mod:`hierac`.

Each subclasses the built-in one a caller would catch anyway (``ValueError``, ``TypeError``, ``ImportError``,
``RuntimeError``, ``UserWarning``), so ``except ValueError`` keeps working. This module imports nothing, so any
layer may use it.
"""


class TreeError(ValueError):
    """A tree that cannot be loaded: each line names the path in the tree and what was expected."""


class SeamWarning(UserWarning):
    """A parameter spans one full turn but is drawn from a Gaussian, whose mean has a seam where low meets high."""


class TreeSpaceMismatch(ValueError):
    """The action tree does not fit the env's action space; the message names the node and both shapes."""


class ActionMaskError(ValueError):
    """An env's action mask has the wrong shape or masks out every option of a node it can reach."""


class ObservationSpaceError(TypeError):
    """An observation space hierac cannot flatten; the message names the place in the space."""


class NonFiniteError(ValueError):
    """An observation, reward or loss is NaN or infinite; training stops instead of learning from it."""


class ResumeMismatch(ValueError):
    """A run folder resumed with another tree, config or env than it was started with; the message names each."""


class EnvOutputError(ValueError):
    """An env returned a value its spaces do not allow (an observation of another shape, a reward that is not
    a number); the message names the env, its index in the vector env and what was expected."""


class MissingDependency(ImportError):
    """An optional dependency needed for this feature is not installed; the message says how to install it."""


class UsageError(Exception):
    """A mistake on the command line the user can fix: the CLI prints it as one line and exits 2."""


class CellsFailed(RuntimeError):
    """Cells that failed every attempt: ``failures`` maps each cell's name to its attempts' errors."""

    def __init__(self, failures: dict[str, list[str]]):
        self.failures = failures
        lines = [f"{len(failures)} cell(s) failed every attempt:"]
        for name, errors in failures.items():
            lines.append(f"- {name} ({len(errors)} attempts); last error:\n{errors[-1].rstrip()}")
        super().__init__("\n".join(lines))
