"""The ``hierac`` command line, a thin layer over the Python API.

    hierac train moving hierac_envs/Moving-v0 --steps 200000
    hierac train --resume runs/moving_Moving_seed0
    hierac eval runs/moving_Moving_seed0
    hierac render runs/moving_Moving_seed0 --out episode.gif
    hierac tree football_3level --png tree.png
    hierac plot runs/moving_Moving_seed0 runs/moving_Moving_seed1 --out curves.png
    hierac table ...
    hierac tune ...
    hierac suite ...

Exit codes: 0 success; 2 a usage or input mistake, reported as one line on stderr that says what to fix;
1 an unexpected error (with its traceback); 130 interrupted (a run folder can then be resumed).
"""

from __future__ import annotations

import argparse
import importlib
import json
import pickle
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import torch
import yaml

import hierac
from hierac.agent import load_state
from hierac.baselines import BASELINES
from hierac.bundled import bundled_tree_name, bundled_trees
from hierac.errors import MissingDependency, NonFiniteError, ResumeMismatch, UsageError
from hierac.runs import AGENT, CHECKPOINT, CHECKPOINT_FORMAT, RunFolder
from hierac.vector import make_env, observation_encoder

DEFAULT_STEPS = 200_000


USER_ERRORS = (
    UsageError,
    hierac.TreeError,
    hierac.TreeSpaceMismatch,
    NonFiniteError,
    ResumeMismatch,
    FileNotFoundError,
    FileExistsError,
    MissingDependency,
    gym.error.Error,  # NameNotFound, NamespaceNotFound, VersionNotFound, ...: unknown env ids
)


def one_line(exc: BaseException) -> str:
    """A (possibly multi-line) error message as one line: ``head: item; item`` for TreeError's list form."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()] or [type(exc).__name__]
    head, rest = lines[0], lines[1:]
    return f"{head} {'; '.join(rest)}" if rest else head


# helpers shared by the commands


def _positive_int(text: str) -> int:
    try:
        value = int(text.replace("_", ""))
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a success rate in (0, 1], e.g. 0.95, got {text!r}")
    return value


def _short_env_name(env_id: str) -> str:
    """``hierac_envs/Moving-v0`` -> ``Moving``; ``pkg.mod:Platform-v1`` -> ``Platform``."""
    name = env_id.rsplit(":", 1)[-1].rsplit("/", 1)[-1]
    return name.rsplit("-v", 1)[0] if "-v" in name else name


def _load_tree(given: str | Path) -> hierac.ActionTree:
    """A tree from a YAML file, or a bundled tree by name or env id (``moving``, ``hierac_envs/Moving-v0``)."""
    if Path(given).is_file():
        return hierac.load_tree(Path(given))
    if bundled_tree_name(str(given)) is None:
        raise FileNotFoundError(f"action tree file not found: {given} (bundled trees: {', '.join(bundled_trees())})")
    return hierac.load_tree(str(given))


def _check_env(env_id: str, tree: hierac.ActionTree | None) -> None:
    """Make the env once: an unknown id, an observation space hierac cannot flatten or a tree that does not fit
    fail here."""
    try:
        env = make_env(env_id)
    except (gym.error.Error, ModuleNotFoundError) as exc:  # an unknown id, or module:Env-v0 with a bad module
        raise UsageError(f"env {env_id!r}: {one_line(exc)}") from None
    try:
        observation_encoder(env.observation_space, env_id)
        if tree is None:
            hierac.infer_tree(env.action_space, name=env_id)
        else:
            hierac.make_codec(tree, env.action_space)
    except TypeError as exc:
        raise UsageError(one_line(exc)) from None
    finally:
        env.close()


def _config(path: str | None, n_envs: int | None, algo: str) -> Any:
    """What to pass as ``config=``: an HPPOConfig (the file's fields, n_envs overridden) for H-PPO."""
    if algo != "hppo":
        if n_envs is not None:
            raise UsageError(f"--envs sets H-PPO's n_envs; for algo {algo!r} set it in its --config file")
        return path
    try:
        config = hierac.load_config(path)
        if n_envs is not None:
            config = hierac.HPPOConfig(**{**config.model_dump(), "n_envs": n_envs})
    except yaml.YAMLError as exc:
        raise UsageError(f"config file {path} is not valid YAML: {one_line(exc)}") from None
    except ValueError as exc:  # pydantic's ValidationError included
        raise UsageError(one_line(exc)) from None
    return config


def _read_meta(run: Path) -> dict[str, Any]:
    """A run folder's run.json ({env, algo, seed, total_steps}), or {} if it has none."""
    meta_file = run / "run.json"
    if not meta_file.is_file():
        return {}
    try:
        meta = json.loads(meta_file.read_text())
    except ValueError as exc:
        raise UsageError(f"{meta_file} is not valid JSON: {exc}") from None
    return meta if isinstance(meta, dict) else {}


def _locate_run(run: str) -> tuple[Path, Path, dict[str, Any]]:
    """(agent file, run folder, run.json) for a run folder or an agent ``.pt`` path."""
    path = Path(run)
    if path.is_file():
        return path, path.parent, _read_meta(path.parent)
    if not path.is_dir():
        raise FileNotFoundError(f"run folder not found: {path} (give a folder written by `hierac train`, or a .pt)")
    if (path / AGENT).is_file() or not (path / CHECKPOINT).is_file():
        return path / AGENT, path, _read_meta(path)
    print(f"note: {path} has no {AGENT} yet (unfinished run); using its last {CHECKPOINT}", file=sys.stderr)
    return path / CHECKPOINT, path, _read_meta(path)


def _load_agent(path: Path) -> hierac.BaseAgent:
    """An agent from an agent file, or from the agent inside a training checkpoint."""
    if not path.is_file():
        raise FileNotFoundError(f"no agent file {path}: train the run first (`hierac train ... --out {path.parent}`)")
    try:
        if path.name != CHECKPOINT:
            return hierac.load_agent(path)
        state = load_state(path, CHECKPOINT_FORMAT, "hierac training checkpoint")["agent"]
        return hierac.AGENTS[state["algo"]].from_state_dict(state)
    except (ValueError, KeyError, TypeError, RuntimeError, EOFError, pickle.UnpicklingError) as exc:
        raise UsageError(f"cannot load an agent from {path}: {one_line(exc)}") from None


def _one_torch_thread() -> None:
    """Acting is small batched forward passes: extra intra-op threads only contend on a busy machine."""
    torch.set_num_threads(1)


def _run_env(given: str | None, run: Path, meta: dict[str, Any], flag: str) -> str:
    """The env id given on the command line, else the run's."""
    env_id = given or meta.get("env")
    if not isinstance(env_id, str):
        raise UsageError(f"no env id known for {run} (its run.json has none): pass {flag}")
    return env_id


def _open_run(args: argparse.Namespace) -> tuple[Path, Path, hierac.BaseAgent, str]:
    """(agent file, run folder, agent, env id) of ``args.run``, the env checked against the agent's tree."""
    agent_file, run, meta = _locate_run(args.run)
    agent = _load_agent(agent_file)
    env_id = _run_env(args.env, run, meta, "--env ID")
    _check_env(env_id, agent.tree)
    _one_torch_thread()
    return agent_file, run, agent, env_id


# commands


def cmd_train(args: argparse.Namespace) -> int:
    if args.resume is not None:
        return _resume(args)
    if args.tree is None or args.env is None:
        raise UsageError("train needs TREE and ENV, e.g. `hierac train moving hierac_envs/Moving-v0`")
    tree = None if args.tree == "auto" else _load_tree(args.tree)
    if args.algo != "hppo" and args.algo not in BASELINES:
        known = ["hppo", *sorted(BASELINES)]
        raise UsageError(f"unknown --algo {args.algo!r}; known: {', '.join(known)}")
    config = _config(args.config, args.envs, args.algo)
    _check_env(args.env, tree)
    seed = 0 if args.seed is None else args.seed
    out = Path(args.out or f"runs/{'auto' if tree is None else tree.name}_{_short_env_name(args.env)}_seed{seed}")
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UsageError(
            f"run folder {out} already exists and is not empty: continue it with `hierac train --resume {out}`, "
            "or choose another folder with --out"
        )
    hppo = args.algo == "hppo"  # run folders (and resume) are H-PPO's; a baseline's agent is saved below
    return _train(args, out, tree, args.env, seed=seed, config=config, total_steps=args.steps or DEFAULT_STEPS,
                  algo=args.algo, run_dir=out if hppo else None, checkpoint_every=args.checkpoint_every)  # fmt: skip


def _resume(args: argparse.Namespace) -> int:
    run = Path(args.resume)
    if not (run / CHECKPOINT).is_file():
        raise UsageError(f"cannot resume {run}: it has no {CHECKPOINT} (is it a run folder written by `hierac train`?)")
    if args.config is not None or args.envs is not None:
        raise UsageError(f"--resume continues with the run's own config ({run / 'config.yaml'}): drop --config/--envs")
    if args.out is not None and Path(args.out).resolve() != run.resolve():
        raise UsageError(f"--resume continues in {run} itself: drop --out")
    meta = _read_meta(run)
    env_id = _run_env(args.env, run, meta, "ENV")
    tree, saved = None if args.tree in (None, "auto") else _load_tree(args.tree), _load_tree(run / "tree.yaml")
    if tree is not None and tree != saved:
        raise UsageError(f"{args.tree} is not the tree {run} was trained with ({run / 'tree.yaml'}): drop TREE")
    _check_env(env_id, saved)
    steps = args.steps or meta.get("total_steps") or DEFAULT_STEPS
    return _train(args, run, tree, env_id, seed=args.seed, total_steps=steps, resume=run,
                  checkpoint_every=args.checkpoint_every)  # fmt: skip


def _train(args: argparse.Namespace, out: Path, tree: Any, env_id: str, **kwargs: Any) -> int:
    try:
        agent = hierac.train(tree, env_id, verbose=0 if args.quiet else 1, stop_at_success=args.stop_at_success,
                             **kwargs)  # fmt: skip
    except KeyboardInterrupt:
        print(f"\ninterrupted; continue with: hierac train --resume {out}", file=sys.stderr)
        return 130
    folder = RunFolder(out)
    if not folder.agent.is_file():
        agent.save(folder.agent)
    last = agent.history[-1] if agent.history else {}
    steps = f" after {int(last['steps']):,d} env steps" if "steps" in last else ""
    print(f"trained{steps}; run folder {out}")
    print(f"next: hierac eval {out}  |  hierac render {out}  |  hierac plot {out}")
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    agent_file, _, agent, env_id = _open_run(args)
    stats = agent.evaluate(env_id, episodes=args.episodes, deterministic=not args.stochastic, seed=args.seed)
    success = stats["success_rate"]
    rows = [
        ("agent", str(agent_file)),
        ("env", env_id),
        ("episodes", f"{stats['episodes']} ({'stochastic' if args.stochastic else 'greedy'}, seed {args.seed})"),
        ("success rate", "not reported by the env" if success is None else f"{success:.1%}"),
        ("mean return", f"{stats['mean_return']:.3f} ± {stats['std_return']:.3f} (std)"),
        ("mean length", f"{stats['mean_length']:.1f} steps"),
    ]
    width = max(len(name) for name, _ in rows)
    print("\n".join(f"{name:<{width}}  {value}" for name, value in rows))
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    from hierac.render import render_episode

    _, run, agent, env_id = _open_run(args)
    out = Path(args.out) if args.out else run / "episode.gif"
    result = render_episode(agent, env_id, out, seed=args.seed, max_steps=args.max_steps, fps=args.fps)
    success = {None: "not reported", True: "yes", False: "no"}[result["success"]]
    print(f"wrote {out}: {result['frames']} frames, {result['steps']} steps, return {result['return']:.3f}, "
          f"success {success}")  # fmt: skip
    return 0


def cmd_tree(args: argparse.Namespace) -> int:
    from hierac.plot import draw_tree, format_tree

    tree = _load_tree(args.file)
    print(format_tree(tree))
    if args.png:
        print(f"wrote {draw_tree(tree, args.png)}")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from hierac.plot import plot_runs

    try:
        out = plot_runs(args.runs, args.out, labels=args.labels)
    except ValueError as exc:  # a label count that does not match, or a CSV without the expected columns
        raise UsageError(one_line(exc)) from None
    print(f"wrote {out}")
    return 0


def cmd_runner(command: str, argv: Sequence[str]) -> int:
    """``hierac table ...`` or ``hierac suite ...``: hand the arguments to :func:`hierac.table.main` (the
    results-table runner) or :func:`hierac.suite.main` (the defaults suite)."""
    module = f"hierac.{command}"
    try:
        runner = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name not in (module, "hierac"):
            raise
        print(f"error: `hierac {command}` needs {module}, which this install lacks", file=sys.stderr)
        return 2
    return int(runner.main(list(argv)) or 0)


def cmd_tune(argv: Sequence[str]) -> int:
    """``hierac tune ...``: hand the arguments to the tuner, :func:`hierac.tuning.main`."""
    from hierac.tuning import main as tune_main

    return int(tune_main(list(argv)) or 0)


# the parser

TRAIN_EPILOG = """\
examples:
  hierac train moving hierac_envs/Moving-v0 --steps 200000 --seed 0      (moving: a bundled tree)
  hierac train my_trees/moving.yaml hierac_envs/Moving-v0                (a tree file)
  hierac train football_3level hierac_envs/Football3Level-v0 --config cfg.yaml --envs 16
  hierac train auto CartPole-v1 --steps 50000 --out runs/cartpole
  hierac train --resume runs/moving_Moving_seed0            (after Ctrl-C or a crash)
  hierac train --resume runs/moving_Moving_seed0 --steps 400000   (train it longer)

The run folder holds tree.yaml, config.yaml, run.json, metrics.csv (one row per update), checkpoint.pt,
agent.pt at the end, and TensorBoard logs when tensorboard is installed (tensorboard --logdir runs)."""

EVAL_EPILOG = """\
examples:
  hierac eval runs/moving_Moving_seed0
  hierac eval runs/moving_Moving_seed0 --episodes 500 --stochastic
  hierac eval path/to/agent.pt --env hierac_envs/Moving-v0"""

RENDER_EPILOG = """\
examples:
  hierac render runs/moving_Moving_seed0                     (writes runs/moving_Moving_seed0/episode.gif)
  hierac render runs/football3_seed0 --out goal.gif --seed 3 --fps 15"""

TREE_EPILOG = """\
examples:
  hierac tree moving
  hierac tree hierac_envs/Football3Level-v0 --png football_3level.png   (the env's bundled tree)
  hierac tree my_trees/moving.yaml"""

PLOT_EPILOG = """\
examples:
  hierac plot runs/moving_Moving_seed0 --out moving.png
  hierac plot runs/moving_*_seed* runs/football_*_seed* --out curves.png
  hierac plot runs/a runs/b --labels baseline conditioned --out compare.png

Runs whose folder names differ only in a trailing _seed<N> (or folders named seed<N> in one parent folder)
become one curve: the mean over seeds, with a band from their minimum to their maximum."""


def _add_run_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("run", metavar="RUN", help="a run folder written by `hierac train`, or an agent .pt file")
    p.add_argument("--env", metavar="ID", help="env id to use instead of the one in RUN/run.json")
    p.add_argument("--seed", type=int, default=0, help="seed of the episodes' resets (default: 0)")


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser of every subcommand."""
    parser = _Parser(prog="hierac", description="H-PPO for parameterized and hierarchical action spaces.",
                     epilog="Run `hierac COMMAND --help` for each command's options and examples.")  # fmt: skip
    parser.add_argument("--version", action="version", version=f"hierac {hierac.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    fmt: dict[str, Any] = {"formatter_class": argparse.RawDescriptionHelpFormatter}
    bundled = ", ".join(bundled_trees())

    p = sub.add_parser("train", help="train an agent into a run folder", epilog=TRAIN_EPILOG, **fmt,
                       description="Train H-PPO (or a baseline) on ENV with action tree TREE.")  # fmt: skip
    p.add_argument("tree", metavar="TREE", nargs="?", help=f"action tree YAML file, a bundled tree ({bundled}), "
                   "or 'auto' to infer one from the env's action space (optional with --resume: the run's "
                   "tree)")  # fmt: skip
    p.add_argument("env", metavar="ENV", nargs="?", help="gymnasium env id: hierac_envs/<Name>-v0, any registered "
                   "id, or module:Env-v0 to import module first (optional with --resume: the run's env)")  # fmt: skip
    p.add_argument("--steps", type=_positive_int, metavar="N", help=f"env steps to train for, rounded up to whole "
                   f"rollouts (default: {DEFAULT_STEPS:,d}; with --resume: the run's total)")  # fmt: skip
    p.add_argument("--seed", type=int, metavar="S", help="seed for torch, numpy and the envs (default: 0)")
    p.add_argument("--config", metavar="FILE", help="YAML file of H-PPO config fields (see hierac.HPPOConfig)")
    p.add_argument("--envs", type=_positive_int, metavar="K", help="parallel envs; overrides the config's n_envs")
    p.add_argument("--algo", default="hppo", metavar="A", help="'hppo' (default) or a baseline's name")
    p.add_argument("--out", metavar="DIR", help="run folder to create; must not hold files yet "
                   "(default: runs/<tree name>_<env name>_seed<S>)")  # fmt: skip
    p.add_argument("--resume", metavar="RUN", help="continue RUN from its last checkpoint up to --steps")
    p.add_argument("--checkpoint-every", type=_positive_int, default=10, metavar="K",
                   help="updates between checkpoints; one is always written at the end (default: 10)")  # fmt: skip
    p.add_argument("--stop-at-success", type=_fraction, metavar="X",
                   help="stop early once the success rate over the last 100 training episodes reaches X")  # fmt: skip
    p.add_argument("--quiet", "-q", action="store_true", help="no progress output")
    p.set_defaults(handler=cmd_train)

    p = sub.add_parser("eval", help="evaluate a trained agent", epilog=EVAL_EPILOG, **fmt,
                       description="Run whole episodes with RUN's agent and print their statistics.")  # fmt: skip
    _add_run_args(p)
    p.add_argument("--episodes", type=_positive_int, default=100, metavar="N", help="episodes (default: 100)")
    p.add_argument("--stochastic", action="store_true", help="sample actions instead of the greedy ones")
    p.set_defaults(handler=cmd_eval)

    p = sub.add_parser("render", help="write a GIF of one greedy episode", epilog=RENDER_EPILOG, **fmt,
                       description="Render one greedy episode of RUN's agent to an animated GIF, each frame "
                       "captioned with the chosen action, its parameters, the reward and the return.")  # fmt: skip
    _add_run_args(p)
    p.add_argument("--out", metavar="FILE", help="GIF to write (default: RUN/episode.gif)")
    p.add_argument("--max-steps", type=_positive_int, metavar="N", help="stop after N steps (default: the env's)")
    p.add_argument("--fps", type=_positive_int, default=10, help="frames per second (default: 10)")
    p.set_defaults(handler=cmd_render)

    p = sub.add_parser("tree", help="print an action tree, optionally draw it", epilog=TREE_EPILOG, **fmt,
                       description="Check an action tree file, print it with kinds and bounds.")  # fmt: skip
    p.add_argument("file", metavar="FILE", help=f"action tree YAML file, or a bundled tree ({bundled})")
    p.add_argument("--png", metavar="OUT", help="also draw the tree to this PNG (needs matplotlib)")
    p.set_defaults(handler=cmd_tree)

    p = sub.add_parser(
        "plot",
        help="plot learning curves of runs",
        epilog=PLOT_EPILOG,
        **fmt,
        description="Draw success rate and return against env steps, mean and spread over seeds.",
    )
    p.add_argument("runs", metavar="RUN", nargs="+", help="run folders (or their metrics.csv files)")
    p.add_argument("--out", metavar="PNG", default="curves.png", help="PNG to write (default: curves.png)")
    p.add_argument("--labels", metavar="LABEL", nargs="+", help="one curve label per RUN instead of folder names")
    p.set_defaults(handler=cmd_plot)

    sub.add_parser("table", help="the results-table runner (hierac table --help for its options)", add_help=False)
    sub.add_parser("tune", help="tune H-PPO's settings on an env with Optuna (hierac tune --help)", add_help=False)
    sub.add_parser("suite", help="the defaults suite (hierac suite --help for its options)", add_help=False)
    return parser


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block) that point to --help."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{message} (see `{self.prog} --help`)")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``hierac`` command line; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if argv[:1] in (["table"], ["suite"]):
            return cmd_runner(argv[0], argv[1:])
        if argv[:1] == ["tune"]:
            return cmd_tune(argv[1:])
        args = build_parser().parse_args(argv)
        return args.handler(args)
    except SystemExit as exc:  # --help and --version exit through argparse
        return exc.code if isinstance(exc.code, int) else 0
    except USER_ERRORS as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
