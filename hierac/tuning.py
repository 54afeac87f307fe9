"""``hierac tune`` and :func:`tune`: Optuna's TPE over H-PPO settings, poor trials pruned on their curve.

    hierac tune moving hierac_envs/Moving-v0 --trials 30 --steps 300000
    hierac tune my_tree.yaml my_pkg.envs:Arm-v0 --trials 50 --steps 1000000 --space space.yaml --jobs 2
    hierac train my_tree.yaml my_pkg.envs:Arm-v0 --config runs/tune/best.yaml

Each trial trains H-PPO with ``hierac.train`` for ``steps`` env steps from seed ``seed`` (the same for every
trial, so that trials differ by their settings only) and is scored by its greedy policy: the mean episode
return over ``episodes`` evaluation episodes, or the success rate (``metric="success"``). The first trial of
a new study is the base config itself (the defaults, or ``config``), so the best trial is never worse than it.

Pruning: at ``CHECKPOINTS`` points of the budget a trial reports its training curve (the metric over the last
100 training episodes); Optuna's ``MedianPruner`` stops it at a point where it is below the median of the
completed trials there (from the second quarter of the budget on, once 4 trials have completed). The pruner runs
where the trial does, against the curves of the trials completed when it started, so trials need no
connection back to the study: they run in local processes (``jobs``) or as Ray tasks (``ray``).

The study lives in ``<out>/study.db`` (SQLite): a killed tune resumes with the same command (a trial cut off
mid-way runs again). A trial that raises (a NaN, a sampled value the config refuses) is recorded failed with
its error and the study goes on. ``<out>/best.yaml`` (the best config so far, for ``hierac train --config``),
``<out>/summary.md`` and ``<out>/trials.png`` are rewritten after every trial.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from hierac.cells import Cell, command_line, open_backend
from hierac.config import HPPOConfig, load_config
from hierac.tree import ActionTree, load_tree
from hierac.tuning_space import DEFAULT_SPACE, Param, base_point, load_space, suggest

CHECKPOINTS = 10  # points of the budget where a trial reports its curve to the pruner
STARTUP_TRIALS = 4  # completed trials before the pruner stops any
WARMUP_CHECKPOINTS = 2  # no pruning in the first quarter of the budget (checkpoints 1 and 2 of 10)
EVAL_SEED = 54_321  # evaluation episodes are seeded apart from training
STUDY = "hierac-tune"
METRICS = {"return": ("return_mean", "mean_return"), "success": ("success_rate", "success_rate")}
OPTUNA_HINT = 'hierac tune needs Optuna: pip install "hierac[ray]"'

__all__ = ["CHECKPOINTS", "DEFAULT_SPACE", "run_trial", "tune"]


def _optuna() -> Any:
    try:
        import optuna
    except ImportError as exc:
        raise ImportError(OPTUNA_HINT) from exc
    optuna.logging.set_verbosity(optuna.logging.WARNING)  # the tune prints its own line per trial
    return optuna


def _judge(reference: list[tuple[float, dict[int, float]]]) -> Any:
    """A trial of an in-memory study that holds the completed trials' curves, for the pruner to decide on."""
    optuna = _optuna()
    pruner = optuna.pruners.MedianPruner(n_startup_trials=STARTUP_TRIALS, n_warmup_steps=WARMUP_CHECKPOINTS)
    study = optuna.create_study(direction="maximize", pruner=pruner)
    for value, curve in reference:
        study.add_trial(optuna.trial.create_trial(value=value, intermediate_values=curve))
    return study.ask()


def run_trial(tree: ActionTree, env: str, config: dict[str, Any], steps: int, seed: int, episodes: int, metric: str,
              reference: list[tuple[float, dict[int, float]]]) -> dict[str, Any]:  # fmt: skip
    """Train and score one trial, pruned on its curve against ``reference`` (the completed trials' values and
    curves); returns ``{"pruned", "curve", "value", "eval", "train_time", "steps"}``."""
    from hierac.api import train

    judge, pruned = _judge(reference), False
    curve: dict[int, float] = {}  # checkpoint -> the metric there
    key, eval_key = METRICS[metric]

    def on_update(metrics: dict[str, float]) -> bool:
        nonlocal pruned
        while len(curve) < CHECKPOINTS and metrics["steps"] >= (len(curve) + 1) * steps / CHECKPOINTS:
            point = len(curve) + 1
            curve[point] = value = metrics.get(key, math.nan)
            if math.isfinite(value):  # no episode has finished yet: nothing to judge
                judge.report(value, point)
                pruned = pruned or bool(judge.should_prune())  # a numpy bool, which JSON refuses
        return not pruned

    start = time.perf_counter()
    agent = train(tree, env, total_steps=steps, seed=seed, config=config, verbose=0, on_update=on_update)
    result = {"pruned": pruned, "curve": curve, "train_time": time.perf_counter() - start,
              "steps": agent.history[-1]["steps"]}  # fmt: skip
    if not pruned:
        stats = agent.evaluate(env, episodes=episodes, seed=EVAL_SEED)
        value = stats[eval_key]
        if value is None:
            raise ValueError(f"metric {metric!r}: env {env!r} reports no success (info['is_success']); use 'return'")
        result |= {"value": float(value), "eval": stats}
    return result


def _open_study(out: Path, settings: dict[str, Any], seed: int) -> Any:
    """The study in ``<out>/study.db``, created or resumed; a resumed one must have the same settings."""
    optuna = _optuna()
    out.mkdir(parents=True, exist_ok=True)
    sampler = optuna.samplers.TPESampler(seed=seed)
    study = optuna.create_study(storage=f"sqlite:///{out / 'study.db'}", study_name=STUDY, direction="maximize",
                                sampler=sampler, load_if_exists=True)  # fmt: skip
    saved = study.user_attrs.get("settings")
    if saved is None:
        study.set_user_attr("settings", settings)
    elif saved != settings:
        changed = sorted(k for k in settings if saved.get(k) != settings[k])
        raise ValueError(f"{out / 'study.db'} is a study with other settings ({', '.join(changed)}); "
                         f"tune into another --out, or with the same settings to resume it")  # fmt: skip
    for trial in study.get_trials(states=(optuna.trial.TrialState.RUNNING,)):  # cut off by a killed tune
        study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
        study.set_user_attr(f"interrupted/{trial.number}", True)
        study.enqueue_trial(trial.params)
    return study


def _counted(study: Any) -> int:
    """Trials that count toward the budget: finished ones, less those cut off by a killed tune (rerun)."""
    interrupted = {k for k in study.user_attrs if k.startswith("interrupted/")}
    return sum(t.state.is_finished() and f"interrupted/{t.number}" not in interrupted for t in study.trials)


def _reference(study: Any) -> list[tuple[float, dict[int, float]]]:
    optuna = _optuna()
    return [(t.value, t.intermediate_values) for t in study.get_trials(states=(optuna.trial.TrialState.COMPLETE,))]


def _record(study: Any, trial: Any, ok: bool, text: str) -> str:
    """Tell the study a trial's outcome; returns its progress word and value."""
    optuna = _optuna()
    if not ok:
        trial.set_user_attr("error", text.strip()[-4000:])
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        return f"failed: {text.strip().splitlines()[-1]}"
    result = json.loads(text)
    for point, value in result["curve"].items():
        if math.isfinite(value):
            trial.report(value, int(point))
    trial.set_user_attr("train_time", result["train_time"])
    if result["pruned"]:
        study.tell(trial, state=optuna.trial.TrialState.PRUNED)
        return f"pruned after {result['steps']:,} steps"
    trial.set_user_attr("eval", result["eval"])
    if not math.isfinite(result["value"]):
        trial.set_user_attr("error", f"the objective is {result['value']}")
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        return f"failed: the objective is {result['value']}"
    study.tell(trial, result["value"])
    return f"{result['value']:.4g}"


def _best_config(study: Any, base: HPPOConfig, space: list[Param]) -> dict[str, Any] | None:
    """The best completed trial's config: the tuned fields and the base config's other non-default fields."""
    optuna = _optuna()
    if not study.get_trials(states=(optuna.trial.TrialState.COMPLETE,)):
        return None
    trial = study.best_trial
    config = load_config({**base.model_dump(), **suggest(optuna.trial.FixedTrial(trial.params), space)})
    fields, defaults = config.model_dump(mode="json"), HPPOConfig().model_dump(mode="json")
    tuned = {p.name for p in space}
    return {k: v for k, v in fields.items() if k in tuned or v != defaults[k]}


def _rows(study: Any, space: list[Param]) -> list[str]:
    """summary.md's table: completed trials by score, then pruned, then failed (with their error)."""
    order = {"COMPLETE": 0, "PRUNED": 1, "FAIL": 2, "RUNNING": 3, "WAITING": 4}
    trials = sorted(study.trials, key=lambda t: (order[t.state.name], -(t.value or 0.0), t.number))
    lines = ["| Trial | State | Score | Train time | " + " | ".join(p.name for p in space) + " |",
             "|---" * (4 + len(space)) + "|"]  # fmt: skip
    for t in trials:
        score = f"{t.value:.4g}" if t.value is not None else "–"
        error = t.user_attrs.get("error", "").splitlines()[-1:] or [""]
        state = t.state.name.lower() + (f": {error[0]}" if error[0] else "")
        seconds = t.user_attrs.get("train_time")
        time_ = "–" if seconds is None else f"{seconds:.0f} s"
        values = " | ".join(_short(t.params.get(p.name, "–")) for p in space)
        lines.append(f"| {t.number} | {state} | {score} | {time_} | {values} |")
    return lines


def _write_outputs(study: Any, out: Path, base: HPPOConfig, space: list[Param], command: str) -> dict[str, Any] | None:
    """best.yaml, summary.md and trials.png from the study as it stands; returns the best config."""
    from hierac.plot import MissingDependency, plot_trials

    best, settings = _best_config(study, base, space), study.user_attrs["settings"]
    header = [f"# Tuning H-PPO on {settings['env']}", "", f"Command: `{command}`. {len(study.trials)} trials of "
              f"{settings['steps']:,} env steps (seed {settings['seed']}); score: the greedy policy's "
              f"{settings['metric']} over {settings['episodes']} episodes.", ""]  # fmt: skip
    if best is not None:
        trial = study.best_trial
        (out / "best.yaml").write_text(f"# hierac tune: trial {trial.number}, score {trial.value:.6g}\n"
                                       + yaml.safe_dump(best, sort_keys=False))  # fmt: skip
        header += [f"Best: trial {trial.number}, score {trial.value:.4g}; its config: best.yaml.", ""]
    (out / "summary.md").write_text("\n".join(header + _rows(study, space)) + "\n")
    points = [(t.number, t.value, "complete") for t in study.trials if t.state.name == "COMPLETE"]
    points += [(t.number, list(t.intermediate_values.values())[-1], "pruned") for t in study.trials
               if t.state.name == "PRUNED" and t.intermediate_values]  # fmt: skip
    try:
        plot_trials(points, out / "trials.png", settings["metric"], title=f"hierac tune: {settings['env']}")
    except MissingDependency:
        pass  # the table and best.yaml are the results; the picture needs the plot extra
    return best


def tune(
    tree: ActionTree | dict | str | Path | None,
    env: str,
    *,
    trials: int,
    steps: int,
    out: str | Path = "runs/tune",
    config: HPPOConfig | dict | str | Path | None = None,
    space: Mapping[str, Any] | str | Path | None = None,
    seed: int = 0,
    episodes: int = 20,
    metric: str = "return",
    jobs: int = 1,
    ray: bool | str = False,
    command: str = "hierac.tune(...)",
) -> dict[str, Any] | None:
    """Tune H-PPO's settings on ``env`` with Optuna's TPE; the study, best.yaml, summary.md and trials.png in ``out``.

    Args:
        tree: the action tree (a bundled tree's name, a path, YAML text, a dict), or None to infer it.
        env: a gymnasium env id (also ``module:Name-v0``, which imports the module first, in every worker).
        trials: trials in the study, counting those of earlier invocations into the same ``out``.
        steps: env steps per trial.
        out: the study folder; an existing study there is resumed (it must have the same settings).
        config: the base config the sampled fields go into (default: :class:`HPPOConfig`'s defaults).
        space: the search space (see :mod:`hierac.tuning_space`); default :data:`DEFAULT_SPACE`.
        seed: the training seed of every trial, and the sampler's seed.
        episodes: greedy evaluation episodes that score a trial.
        metric: ``"return"`` (mean episode return) or ``"success"`` (success rate), of the greedy policy.
        jobs: trials at once (local processes, or Ray tasks with ``ray``).
        ray: False for local processes; True or a cluster address to run the trials as Ray tasks.
        command: how the tune was started, for summary.md.

    Returns:
        The best config's fields (as in best.yaml), or None if no trial completed.
    """
    if metric not in METRICS:
        raise ValueError(f"metric: expected one of {sorted(METRICS)}, got {metric!r}")
    if min(trials, steps, episodes, jobs) < 1:
        raise ValueError(f"trials, steps, episodes and jobs must be >= 1, got {trials}, {steps}, {episodes}, {jobs}")
    tree = None if tree is None else load_tree(tree)
    base, params, out = load_config(config), load_space(space), Path(out)
    settings = {"tree": None if tree is None else tree.to_dict(), "env": env, "steps": steps, "seed": seed,
                "episodes": episodes, "metric": metric, "config": base.model_dump(mode="json"),
                "space": [repr(p) for p in params]}  # fmt: skip
    study = _open_study(out, settings, seed)
    if not study.trials:
        study.enqueue_trial(base_point(params, base))  # the base config is trial 0
    task = {"tree": tree, "env": env, "steps": steps, "seed": seed, "episodes": episodes, "metric": metric}
    running: dict[Any, Any] = {}  # backend handle -> its optuna trial
    start = time.perf_counter()
    with open_backend(jobs=jobs, ray=ray) as backend:
        while _counted(study) + len(running) < trials or running:
            while len(running) < jobs and _counted(study) + len(running) < trials:
                trial = study.ask()
                try:
                    trial_config = load_config({**base.model_dump(), **suggest(trial, params)})
                except ValueError as exc:  # a sampled combination the config refuses
                    print(f"[trial {trial.number}] {_record(study, trial, False, str(exc))}", flush=True)
                    continue
                kwargs = {**task, "config": trial_config, "reference": _reference(study)}
                running[backend.submit(Cell(("trial", str(trial.number)), run_trial, kwargs))] = trial
            for handle, ok, text in backend.results() if running else ():  # none left when the last were refused
                trial = running.pop(handle)
                outcome = _record(study, trial, ok, text)
                _write_outputs(study, out, base, params, command)
                print(_progress(study, trial, outcome, trials, time.perf_counter() - start), flush=True)
    best = _write_outputs(study, out, base, params, command)
    print("\n".join(_rows(study, params)[:12]), f"\nstudy, best.yaml, summary.md, trials.png: {out}", sep="\n")
    return best


def _short(value: Any) -> str:
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _progress(study: Any, trial: Any, outcome: str, trials: int, elapsed: float) -> str:
    params = ", ".join(f"{k}={_short(v)}" for k, v in trial.params.items())
    line = f"[trial {trial.number}, {_counted(study)}/{trials}] {outcome} ({params}); elapsed {elapsed / 60:.1f} min"
    try:
        return line + f"; best {study.best_value:.4g} (trial {study.best_trial.number})"
    except ValueError:  # no trial has completed yet
        return line


def main(argv: list[str] | None = None) -> int:
    """``hierac tune TREE ENV --trials N --steps S [...]``; returns the exit code."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="hierac tune", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n")[1])  # fmt: skip
    parser.add_argument("tree", help="action tree: a bundled tree's name or a YAML file ('auto': from the env)")
    parser.add_argument("env", help="gymnasium env id, also module:Name-v0 (the module is imported first)")
    parser.add_argument("--trials", type=int, required=True, help="trials in the study (earlier ones count)")
    parser.add_argument("--steps", type=int, required=True, help="env steps per trial")
    parser.add_argument("--out", type=Path, default=Path("runs/tune"), help="study folder (default runs/tune)")
    parser.add_argument("--config", help="base config YAML the sampled fields go into (default: the defaults)")
    parser.add_argument("--space", help="search space YAML (default: hierac.tuning_space.DEFAULT_SPACE)")
    parser.add_argument("--seed", type=int, default=0, help="training seed of every trial (default 0)")
    parser.add_argument("--episodes", type=int, default=20, help="greedy episodes scoring a trial (default 20)")
    parser.add_argument("--metric", choices=sorted(METRICS), default="return", help="score (default return)")
    parser.add_argument("--jobs", type=int, default=1, help="trials at once, also on Ray (default 1)")
    parser.add_argument("--ray", nargs="?", const=True, default=False, metavar="ADDRESS",
                        help="run the trials as Ray tasks (see hierac table --help)")  # fmt: skip
    args = parser.parse_args(argv)
    command = command_line("hierac tune", argv)
    try:
        tune(None if args.tree == "auto" else args.tree, args.env, trials=args.trials, steps=args.steps,
             out=args.out, config=args.config, space=args.space, seed=args.seed, episodes=args.episodes,
             metric=args.metric, jobs=args.jobs, ray=args.ray, command=command)  # fmt: skip
    except KeyboardInterrupt:
        print(f"\ninterrupted; the same command resumes the study in {args.out}", file=sys.stderr)
        return 130
    except (ValueError, ImportError) as exc:  # a bad space, a study with other settings, no Optuna
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
