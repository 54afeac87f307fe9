"""The cell runner's local pool: results on disk, resume, retries of failed cells, and stopping its workers."""

import json
import os
import signal
from pathlib import Path

import pytest
from processes import alive, needs_proc, start_driver, wait_for

from hierac.cells import Cell, CellsFailed, load_results, run_cells


def square(x: int) -> dict:
    return {"x": x, "square": x * x, "pid": os.getpid()}


def crash_first_attempt(marker: str) -> dict:
    """Kills its own worker process the first time (a crash no Python handler sees), then succeeds."""
    if not os.path.exists(marker):
        Path(marker).touch()
        os._exit(3)
    return {"survived": True}


def always_raises(message: str) -> dict:
    raise ValueError(message)


def test_cells_are_written_as_they_finish_and_a_rerun_skips_them(tmp_path, capsys):
    cells = [Cell(("squares", f"x{x}"), square, {"x": x}) for x in range(4)]
    results = run_cells(cells, tmp_path, jobs=2)
    assert [r["square"] for r in results] == [0, 1, 4, 9]
    assert len({r["pid"] for r in results}) <= 2  # two workers, reused from cell to cell
    assert json.loads((tmp_path / "cells" / "squares" / "x3.json").read_text())["square"] == 9
    assert "4 cells, 0 already done, 4 to run" in capsys.readouterr().out
    assert run_cells(cells, tmp_path, jobs=2) == results
    assert "4 cells, 4 already done, 0 to run" in capsys.readouterr().out
    assert sorted(r["x"] for r in load_results(tmp_path)) == [0, 1, 2, 3]


def test_a_cell_whose_worker_died_is_retried(tmp_path, capsys):
    marker = tmp_path / "crashed_once"
    cells = [Cell(("crash",), crash_first_attempt, {"marker": str(marker)}), Cell(("ok",), square, {"x": 2})]
    results = run_cells(cells, tmp_path / "out", jobs=1)
    assert results == [{"survived": True}, results[1]] and results[1]["square"] == 4
    assert "crash: attempt 1 failed: the worker process died (exit code 3)" in capsys.readouterr().out


def test_a_cell_failing_every_attempt_is_reported_after_the_others_ran(tmp_path):
    cells = [Cell(("bad",), always_raises, {"message": "sampled lr is negative"})]
    cells += [Cell(("good", str(x)), square, {"x": x}) for x in range(3)]
    with pytest.raises(CellsFailed) as info:
        run_cells(cells, tmp_path, jobs=2, retries=2)
    assert list(info.value.failures) == ["bad"] and len(info.value.failures["bad"]) == 3
    assert "ValueError: sampled lr is negative" in info.value.failures["bad"][-1]
    assert "bad (3 attempts)" in str(info.value)
    assert sorted(p.name for p in (tmp_path / "cells" / "good").iterdir()) == ["0.json", "1.json", "2.json"]
    assert not (tmp_path / "cells" / "bad.json").exists()


def test_bad_arguments_are_refused_before_anything_runs(tmp_path):
    with pytest.raises(ValueError, match="jobs must be >= 1"):
        run_cells([Cell(("a",), square, {"x": 1})], tmp_path, jobs=0)
    with pytest.raises(ValueError, match="same name"):
        run_cells([Cell(("a",), square, {"x": 1}), Cell(("a",), square, {"x": 2})], tmp_path)


SLEEPER = """
import os, sys, time
from pathlib import Path
from hierac.cells import Cell, run_cells

def sleep_cell(pids: str) -> dict:
    (Path(pids) / str(os.getpid())).touch()
    time.sleep(300)
    return {}

if __name__ == "__main__":
    run_cells([Cell(("c", str(i)), sleep_cell, {"pids": sys.argv[1]}) for i in range(4)], sys.argv[2], jobs=2)
"""


@needs_proc
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_stopping_the_driver_stops_its_workers_mid_cell(tmp_path, sig):
    script, pids = tmp_path / "sleeper.py", tmp_path / "pids"
    script.write_text(SLEEPER)
    pids.mkdir()
    driver = start_driver([str(script), str(pids), str(tmp_path / "out")], tmp_path)
    try:
        wait_for(lambda: len(list(pids.iterdir())) == 2, 300, "two workers to start their cells")
        workers = [int(p.name) for p in pids.iterdir()]
        os.kill(driver.pid, sig)  # the driver alone; SIGKILL runs no handler, so the workers must notice its end
        output = driver.communicate(timeout=120)[0]  # a loaded machine can take tens of seconds to unwind
        wait_for(lambda: not any(alive(pid) for pid in workers), 10, f"workers {workers} to end")
        if sig == signal.SIGINT:
            assert "interrupted: finished cells are kept in" in output
    finally:
        driver.kill()
        driver.communicate()
