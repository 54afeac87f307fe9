"""Progress reporting: plain lines off a terminal, a live bar on one, silence at verbose=0; TensorBoard logs."""

import io
import math

import pytest

from hierac.progress import Progress, TensorBoardLogger, format_bar, tensorboard_available


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


class Clock:
    """A hand-driven time source."""

    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def metrics(steps, success=math.nan, ret=math.nan, sps=1000.0):
    return {
        "steps": steps, "time": steps / sps, "sps": sps, "episodes": steps // 100, "return_mean": ret,
        "success_rate": success, "v_loss": 0.5, "explained_variance": 0.25, "approx_kl/action": 0.01,
        "entropy/action": 1.0,
    }  # fmt: skip


def test_off_a_terminal_a_plain_line_every_interval_and_a_final_one():
    stream, clock = io.StringIO(), Clock()
    progress = Progress(10_000, stream=stream, log_every=5.0, clock=clock)
    for t, steps in [(1, 1000), (2, 2000), (6, 3000), (7, 4000), (8, 5000)]:
        clock.now = t
        progress.update(metrics(steps, success=0.5, ret=1.25))
    progress.close()
    progress.close()  # a second close adds nothing
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue()
    assert len(lines) == 2, lines  # the one at t=6 and the final one at close
    assert "3,000/10,000" in lines[0] and "5,000/10,000" in lines[1]
    assert "success  50.0%" in lines[1] and "return    1.250" in lines[1] and "ETA 0:05" in lines[1]


def test_the_last_update_is_shown_at_once_and_not_again_at_close():
    stream, clock = io.StringIO(), Clock()
    progress = Progress(2000, stream=stream, clock=clock)
    progress.update(metrics(1000))
    progress.update(metrics(2000))
    progress.close()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1
    assert "2,000/2,000 (100%)" in lines[0]
    assert "success      -" in lines[0]  # NaN before any episode


def test_on_a_terminal_a_bar_redrawn_in_place_at_most_every_refresh():
    stream, clock = FakeTTY(), Clock()
    progress = Progress(10_000, stream=stream, refresh=0.1, clock=clock)
    for i in range(1, 12):
        clock.now = i * 0.02  # 50 updates a second: only every fifth is drawn
        progress.update(metrics(i * 500, success=0.25, ret=-2.0))
    progress.close()
    out = stream.getvalue()
    assert out.count("\r") == 3  # at 0.10 s, 0.20 s, and the last metrics (0.22 s, not shown yet) at close
    assert out.endswith("\n")
    last = out.rstrip("\n").split("\r")[-1]
    assert "|" in last and "#" in last
    assert "5,500/10,000" in last and "steps/s" in last and "success 25.0%" in last and "return -2" in last
    assert "ETA 0:04" in last


@pytest.mark.parametrize("width", [20, 60, 100, 200])
def test_the_bar_fits_the_terminal(width):
    line = format_bar(metrics(123_456, success=0.5, ret=-1.5), 1_000_000, width)
    assert 0 < len(line) < width


@pytest.mark.parametrize("stream", [io.StringIO(), FakeTTY()])
def test_verbose_0_is_silent(stream):
    progress = Progress(100, verbose=0, stream=stream, refresh=0, log_every=0)
    progress.update(metrics(50))
    progress.update(metrics(100))
    progress.close()
    assert stream.getvalue() == ""


@pytest.mark.skipif(tensorboard_available(), reason="tensorboard is installed")
def test_tensorboard_logger_without_tensorboard_is_a_no_op(tmp_path):
    with TensorBoardLogger(tmp_path / "tb") as logger:
        assert not logger.enabled
        logger.log(metrics(100), step=100)
    assert not (tmp_path / "tb").exists()


@pytest.mark.skipif(not tensorboard_available(), reason="needs the tensorboard extra")
def test_tensorboard_logger_writes_every_numeric_metric_at_env_steps(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    with TensorBoardLogger(tmp_path / "tb") as logger:
        assert logger.enabled
        logger.log(metrics(128, success=0.5))
        logger.log({**metrics(256), "note": "text is skipped"})
    events = EventAccumulator(str(tmp_path / "tb"))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {"sps", "success_rate", "v_loss", "approx_kl/action", "entropy/action"} <= tags
    assert "note" not in tags and "steps" not in tags
    assert [e.step for e in events.Scalars("v_loss")] == [128, 256]
    assert events.Scalars("success_rate")[0].value == pytest.approx(0.5)
