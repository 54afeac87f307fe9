"""The ``hierac`` command line: one-line errors with exit 2 for user mistakes, and train -> eval -> render ->
plot on a tiny real run."""

import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

import hierac
from hierac.cli import main

ROOT = Path(__file__).resolve().parents[1]
MOVING = str(ROOT / "action_trees" / "moving.yaml")
TINY = "n_steps: 64\nn_epochs: 2\n"  # with --envs 2: 128 env steps per update


def run_cli(capsys, *argv):
    """(exit code, stdout, stderr) of ``hierac argv...`` in this process."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err, *fragments):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and "Traceback" not in err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


@pytest.fixture
def files(tmp_path):
    (tmp_path / "bad_tree.yaml").write_text(
        "name: bad\nroot:\n  kind: discrete\n  options:\n    a: {kind: continuous, params: {p: [1, 0]}}\n"
        "    b: {kind: bogus}\n"
    )
    (tmp_path / "bad_config.yaml").write_text("n_stepz: 64\n")
    (tmp_path / "tiny.yaml").write_text(TINY)
    return tmp_path


@pytest.mark.parametrize(
    ("argv", "fragments"),
    [
        (["train", "{tmp}/bad_tree.yaml", "hierac_envs/Moving-v0"],
         ["bad_tree.yaml", "root.options.a.params.p: bounds must satisfy low < high", "; root.options.b"]),
        (["train", "{tmp}/missing.yaml", "hierac_envs/Moving-v0"], ["action tree file not found", "missing.yaml"]),
        (["train", MOVING, "hierac_envs/Movin-v0"], ["hierac_envs/Movin-v0", "Did you mean: `Moving`"]),
        (["train", MOVING, "no_such_module:Thing-v0"], ["no_such_module"]),
        (["train", MOVING, "hierac_envs/Football3Level-v0"], ["node 'action'", "does not fit the env's action space"]),
        (["train", MOVING, "hierac_envs/Moving-v0", "--config", "{tmp}/bad_config.yaml"],
         ["invalid HPPOConfig", "bad_config.yaml", "n_stepz", "did you mean 'n_steps'?"]),
        (["train", MOVING, "hierac_envs/Moving-v0", "--config", "{tmp}/nothere.yaml"], ["config file not found"]),
        (["train", MOVING, "hierac_envs/Moving-v0", "--steps", "lots"], ["--steps", "positive integer", "--help"]),
        (["train", MOVING, "hierac_envs/Moving-v0", "--algo", "sarsa"], ["unknown --algo 'sarsa'", "hppo"]),
        (["train", MOVING], ["train needs TREE and ENV"]),
        (["train", "--resume", "{tmp}"], ["cannot resume", "no checkpoint.pt"]),
        (["eval", "{tmp}/no_run"], ["run folder not found", "no_run"]),
        (["render", "{tmp}/no_run"], ["run folder not found"]),
        (["plot", "{tmp}/no_run"], ["no metrics.csv in", "no_run"]),
        (["tree", "{tmp}/bad_tree.yaml"], ["invalid action tree"]),
        (["frobnicate"], ["invalid choice: 'frobnicate'"]),
    ],
)  # fmt: skip
def test_user_mistakes_exit_2_with_one_line(capsys, files, argv, fragments):
    code, _, err = run_cli(capsys, *(a.replace("{tmp}", str(files)) for a in argv))
    assert_one_line_error(code, err, *fragments)


def test_train_refuses_an_existing_default_run_folder(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "runs" / "moving_Moving_seed4").mkdir(parents=True)
    (tmp_path / "runs" / "moving_Moving_seed4" / "metrics.csv").write_text("update,steps\n")
    code, _, err = run_cli(capsys, "train", MOVING, "hierac_envs/Moving-v0", "--seed", "4")
    assert_one_line_error(code, err, "runs/moving_Moving_seed4 already exists", "--resume")


@pytest.mark.parametrize("command", ["train", "eval", "render", "tree", "plot"])
def test_every_command_has_help_with_examples(capsys, command):
    code, out, _ = run_cli(capsys, command, "--help")
    assert code == 0
    assert "examples:" in out and f"hierac {command} " in out


def test_tree_prints_the_tree_and_draws_it(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "tree", ROOT / "action_trees" / "football_3level.yaml", "--png", tmp_path / "t.png")
    assert code == 0
    assert "football_3level: 3 levels" in out and "└── shoot: discrete leaf" in out
    assert (tmp_path / "t.png").stat().st_size > 0


def test_table_hands_its_arguments_to_the_table_runner(capsys):
    code, out, err = run_cli(capsys, "table", "--help")
    assert code == 0 and "usage:" in out


def test_python_m_hierac_runs_the_cli(tmp_path):
    result = subprocess.run([sys.executable, "-m", "hierac", "eval", "no_such_run"], capture_output=True, text=True,
                            cwd=tmp_path)  # fmt: skip
    assert_one_line_error(result.returncode, result.stderr, "run folder not found")


def test_train_takes_a_synthetic_task_id_without_an_import(tmp_path):
    """hierac's own namespaces need no import: hierac_synthetic/... trains from a fresh ``python -m hierac``."""
    import hierac.synthetic

    (tmp_path / "aim.yaml").write_text(hierac.load_tree(hierac.synthetic.TREES["aim"]).to_yaml())
    (tmp_path / "tiny.yaml").write_text(TINY)
    argv = ["train", "aim.yaml", "hierac_synthetic/Aim-v0", "--steps", "128", "--envs", "2", "--config", "tiny.yaml",
            "--out", "run", "--quiet"]  # fmt: skip
    result = subprocess.run([sys.executable, "-m", "hierac", *argv], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "run" / "agent.pt").is_file()


def test_version(capsys):
    code, out, _ = run_cli(capsys, "--version")
    assert code == 0 and out.strip() == f"hierac {hierac.__version__}"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A tiny real training run from the command line: 2048 Moving steps in 2 envs."""
    base = tmp_path_factory.mktemp("cli")
    folder, config = base / "runs" / "moving_seed0", base / "tiny.yaml"
    config.write_text(TINY)
    argv = ["train", MOVING, "hierac_envs/Moving-v0", "--steps", "2048", "--envs", "2", "--config", config,
            "--out", folder, "--quiet", "--checkpoint-every", "4"]  # fmt: skip
    assert main([str(a) for a in argv]) == 0
    return folder


def test_train_writes_a_run_folder(run):
    for name in ("tree.yaml", "config.yaml", "run.json", "metrics.csv", "checkpoint.pt", "agent.pt"):
        assert (run / name).is_file(), name
    assert len((run / "metrics.csv").read_text().splitlines()) == 1 + 16  # header + one row per update


def test_eval_prints_a_table(capsys, run):
    code, out, _ = run_cli(capsys, "eval", run, "--episodes", "3")
    assert code == 0
    assert "hierac_envs/Moving-v0" in out and "3 (greedy, seed 0)" in out
    assert "success rate" in out and "mean return" in out and "mean length" in out


def test_render_writes_a_gif_with_a_frame_per_step(capsys, run, tmp_path):
    code, out, _ = run_cli(capsys, "render", run, "--out", tmp_path / "ep.gif", "--max-steps", "12", "--seed", "1")
    assert code == 0 and "13 frames" in out
    with Image.open(tmp_path / "ep.gif") as gif:
        assert gif.format == "GIF" and gif.n_frames == 13


def test_plot_draws_the_run(capsys, run, tmp_path):
    code, out, _ = run_cli(capsys, "plot", run, run, "--out", tmp_path / "curves.png")
    assert code == 0
    assert (tmp_path / "curves.png").stat().st_size > 0


def test_resume_continues_the_run_to_more_steps(capsys, run):
    code, _, err = run_cli(capsys, "train", MOVING, "hierac_envs/Moving-v0", "--out", run)
    assert_one_line_error(code, err, "already exists", "--resume")
    code, out, _ = run_cli(capsys, "train", "--resume", run, "--steps", "2560", "--quiet")
    assert code == 0 and "2,560 env steps" in out
    assert len((run / "metrics.csv").read_text().splitlines()) == 1 + 20
