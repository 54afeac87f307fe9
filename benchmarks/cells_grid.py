"""The cell runner's backends on one 12-cell grid: wall time, identical results, overhead per cell.

    python benchmarks/cells_grid.py run --jobs 1 --out /tmp/grid/jobs1
    python benchmarks/cells_grid.py run --jobs 2 --out /tmp/grid/jobs2
    python benchmarks/cells_grid.py run --ray --out /tmp/grid/ray          # a local Ray instance
    python benchmarks/cells_grid.py compare /tmp/grid/jobs1 /tmp/grid/jobs2 /tmp/grid/ray
    python benchmarks/cells_grid.py project --slots 2                      # the full table on N machines

``run``: 12 empty cells (the runner's own cost per cell: start-up, shipping a cell and its result, writing
the JSON), then the grid, H-PPO on the four table tasks x 3 seeds at ``--steps`` env steps with 20
evaluation episodes each (``hierac.table.run_cell``), into a fresh ``--out``; ``timing.json`` records the wall
times. ``compare``: wall-time ratios against the first folder and whether every cell's result (all but its
wall-clock times) is the same in each. ``project``: the full table's makespan on N machines of ``--slots``
cells each, from the training times of the cells in ``results/cells/`` (longest cell first onto the slot free
soonest), scaled by the measured parallel efficiency of 2 cells on one machine.
"""

from __future__ import annotations

import argparse
import heapq
import json
import shutil
import time
from pathlib import Path

from hierac.cells import Cell, add_arguments, load_results, options, run_cells
from hierac.table import TASKS, table_cell

ROOT = Path(__file__).resolve().parents[1]
SEEDS = 3


def empty_cell() -> dict:
    return {}


def run(args: argparse.Namespace) -> None:
    shutil.rmtree(args.out, ignore_errors=True)
    empties = [Cell(("empty", str(i)), empty_cell) for i in range(12)]
    grid = [table_cell(t, TASKS[t], "hppo", s, args.steps, 20) for t in TASKS for s in range(SEEDS)]
    timing = {"options": {"jobs": args.jobs, "ray": args.ray, "steps": args.steps}}
    if args.ray:  # one Ray instance for both sweeps, its start-up timed apart
        import ray

        start = time.perf_counter()
        ray.init(address=None if args.ray is True else args.ray, include_dashboard=False)
        timing["ray_init_s"] = time.perf_counter() - start
    for name, cells in (("empty", empties), ("grid", grid)):
        start = time.perf_counter()
        run_cells(cells, args.out / name, **options(args))
        timing[f"{name}_s"] = time.perf_counter() - start
    timing["train_s"] = sum(c["train_time"] for c in load_results(args.out / "grid"))
    (args.out / "timing.json").write_text(json.dumps(timing, indent=1))
    print(json.dumps(timing))


def _without_times(cell: dict) -> dict:
    curve = [{k: v for k, v in point.items() if k != "time"} for point in cell["curve"]]
    return {**{k: v for k, v in cell.items() if k != "train_time"}, "curve": curve}


def compare(folders: list[Path]) -> None:
    timings = [json.loads((f / "timing.json").read_text()) for f in folders]
    results = [[_without_times(c) for c in load_results(f / "grid")] for f in folders]
    print("| Run | Grid wall time | Ratio to the first | 12 empty cells | Per empty cell | Ray start-up |")
    print("|---|---|---|---|---|---|")
    for folder, t in zip(folders, timings):
        ray = f"{t['ray_init_s']:.1f} s" if "ray_init_s" in t else "–"
        print(f"| {folder.name} | {t['grid_s']:.1f} s | {timings[0]['grid_s'] / t['grid_s']:.2f} "
              f"| {t['empty_s']:.1f} s | {t['empty_s'] / 12 * 1000:.0f} ms | {ray} |")  # fmt: skip
    same = all(r == results[0] for r in results[1:])
    print(f"\n{len(results[0])} cells; every cell identical in all runs (wall-clock times aside): {same}")


def project(slots: int, efficiency: float) -> None:
    times = sorted((c["train_time"] for c in load_results(ROOT / "results")), reverse=True)
    print(f"{len(times)} cells, {sum(times) / 3600:.1f} h of training, longest {times[0] / 60:.0f} min; "
          f"{slots} cells per machine at {efficiency:.2f} parallel efficiency")  # fmt: skip
    print("| Machines | Makespan | Speed-up over one cell at a time |\n|---|---|---|")
    for machines in (1, 2, 4, 8, 16, 32):
        free = [0.0] * (machines * slots)
        for t in times:  # longest processing time first
            heapq.heapreplace(free, free[0] + t / efficiency)
        makespan = max(free)
        print(f"| {machines} | {makespan / 3600:.2f} h | {sum(times) / makespan:.1f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run the empty cells and the grid with one backend")
    add_arguments(p)
    p.add_argument("--steps", type=int, default=4096, help="env steps per grid cell (default 4096)")
    p.add_argument("--out", type=Path, required=True, help="folder, replaced")
    p = sub.add_parser("compare", help="ratios and identical cells of runs (the first is the reference)")
    p.add_argument("folders", type=Path, nargs="+")
    p = sub.add_parser("project", help="the full table's makespan on N machines")
    p.add_argument("--slots", type=int, default=2, help="cells at once per machine (default 2)")
    p.add_argument("--efficiency", type=float, default=1.0,
                   help="time of a cell alone / time beside the others on its machine (default 1)")  # fmt: skip
    args = parser.parse_args()
    if args.command == "run":
        run(args)
    elif args.command == "compare":
        compare(args.folders)
    else:
        project(args.slots, args.efficiency)


if __name__ == "__main__":
    main()
