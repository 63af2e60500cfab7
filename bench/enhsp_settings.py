"""ENHSP command-line settings compared on the HRI tasks and the visible IPC numeric set.

    .venv/bin/python bench/enhsp_settings.py [--settings default,naive,...] [--timeout 120]
                                             [--sets hri,ipc] [--only SUBSTRING]

A setting is a named string of ENHSP options passed through unified-planning
(``UnifiedPlanningPlanner("enhsp", params={"params": ...})``); ``auto`` is the back end's
default (``get_planner("enhsp")``). Each run is conversion + the ENHSP process (JVM start
included); every plan is checked by hriplan's validator. Writes bench/results/enhsp_settings.md
and .csv.
"""

from __future__ import annotations

import argparse
import sys
import time

from _common import RESULTS, machine_header, markdown_table, seconds, write_csv
from hriplan.planner.api import Planner, PlanStatus
from hriplan.planner.backends import UnifiedPlanningPlanner, get_planner
from hriplan.planner.validate import validate_plan
from planners import BenchProblem, hri_problems, ipc_problems

SETTINGS = {
    "default": "-h hadd -s gbfs",  # what up-enhsp passes when given no parameters
    "naive": "-h hadd -s gbfs -gro naive",
    "sat-hmrp": "-planner sat-hmrp",
    "hmrp-naive": "-h hmrp -ha true -s gbfs -gro naive",
    "hmrp-naive-noha": "-h hmrp -s gbfs -gro naive",
    "auto": "",  # hriplan's default: get_planner("enhsp")
}


def planner_for(setting: str) -> Planner:
    if setting == "auto":
        return get_planner("enhsp")
    return UnifiedPlanningPlanner("enhsp", params={"params": SETTINGS[setting]})


def run(problem: BenchProblem, setting: str, timeout: float) -> list[str]:
    domain, task = problem.load()
    started = time.perf_counter()
    result = planner_for(setting).solve(domain, task, timeout=timeout)
    elapsed = time.perf_counter() - started
    status = result.status.value if hasattr(result.status, "value") else str(result.status)
    length = ""
    if result.status is PlanStatus.SOLVED and result.plan is not None:
        valid = validate_plan(domain, task, result.plan).valid
        length = str(len(result.plan)) + ("" if valid else " INVALID")
    return [problem.set_name, problem.name, setting, str(status), length, seconds(elapsed),
            f"{elapsed:.2f}", result.message[:120].replace("|", "/")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", default="default,naive")
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--sets", default="hri,ipc")
    parser.add_argument("--only", default="")
    parser.add_argument("--output", default="enhsp_settings")
    args = parser.parse_args()
    settings = [s.strip() for s in args.settings.split(",") if s.strip()]
    problems: list[BenchProblem] = []
    if "hri" in args.sets:
        problems += list(hri_problems())
    if "ipc" in args.sets:
        problems += list(ipc_problems())
    problems = [p for p in problems if args.only in p.name]
    rows = []
    for problem in problems:
        for setting in settings:
            row = run(problem, setting, args.timeout)
            print(" | ".join(row), file=sys.stderr, flush=True)
            rows.append(row)
    header = ["set", "problem", "setting", "status", "plan length", "time", "seconds", "message"]
    RESULTS.mkdir(parents=True, exist_ok=True)
    command = "bench/enhsp_settings.py " + " ".join(sys.argv[1:])
    lines = machine_header("ENHSP settings", command.strip())
    lines += [f"- `{name}`: `{SETTINGS[name] or 'get_planner(enhsp)'}`" for name in settings]
    lines += [f"- Timeout {args.timeout:g} s per run", ""]
    lines += markdown_table(header[:6] + header[7:], [r[:6] + r[7:] for r in rows])
    (RESULTS / f"{args.output}.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    write_csv(RESULTS / f"{args.output}.csv", header, rows)


if __name__ == "__main__":
    main()
