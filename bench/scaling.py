"""How planning time and memory grow with the number of questionnaire components.

    .venv/bin/python bench/scaling.py [--sizes 10,100,1000] [--timeout 120]

From the shipped Barthel task, a questionnaire of N components is generated: the
introduction, N copies of one Barthel item (the feeding question: four acts, one answer
with three options) and the farewell. For each N, in a fresh subprocess each:

* in-process phases: task compilation (YAML -> PDDL problem), then parse of the general
  domain + the written problem, ground and search by the built-in planner, and the peak RSS
  of that process;
* ``hriplan plan hri.pddl problem.pddl`` as a user runs it: wall time and peak RSS.

Writes bench/results/scaling.md and .csv. Never asserts timings.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from ruamel.yaml import YAML

from _common import RESULTS, machine_header, markdown_table, seconds, write_csv

REPO_ROOT = Path(__file__).resolve().parents[1]
TEMPLATE_TASK = REPO_ROOT / "src" / "hriplan" / "tasks" / "barthel.yaml"
TEMPLATE_ITEM = "feeding"


def questionnaire(components: int) -> dict[str, Any]:
    """A task with ``components`` copies of the template item between intro and farewell."""
    task = YAML(typ="safe").load(TEMPLATE_TASK.read_text(encoding="utf-8"))
    by_id = {component["id"]: component for component in task["components"]}
    item = by_id[TEMPLATE_ITEM]
    items = []
    for number in range(1, components + 1):
        copy_of = copy.deepcopy(item)
        copy_of["id"] = f"item{number:04d}"
        copy_of["title"] = {lang: f"Item {number}" for lang in task["languages"]}
        items.append(copy_of)
    top = max(option["points"] for option in item["acts"][2]["answer"]["options"])
    task["id"] = f"scaling{components}"
    task["title"] = {lang: f"Scaling questionnaire, {components} items"
                     for lang in task["languages"]}
    task["components"] = [by_id["intro"], *items, by_id["farewell"]]
    task["scoring"] = {
        "method": "sum",
        "max": top * components,
        "bands": [{"min": 0, "max": top * components,
                   "label": {lang: "Any score" for lang in task["languages"]}}],
    }
    return task


def write_task(components: int, folder: Path) -> Path:
    path = folder / f"scaling{components}.yaml"
    with path.open("w", encoding="utf-8") as handle:
        YAML().dump(questionnaire(components), handle)
    return path


def child(task_file: Path, problem_file: Path, timeout: float) -> None:
    """Measure one size in this (fresh) process and print a JSON line."""
    from hriplan.model import compile_task
    from hriplan.pddl import load_domain, load_problem
    from hriplan.pddl.writer import write_problem
    from hriplan.planner.backends import get_planner
    from hriplan.planner.validate import validate_plan

    started, cpu_started = time.perf_counter(), time.process_time()
    compiled = compile_task(task_file)
    compiled_at, compile_cpu = time.perf_counter(), time.process_time() - cpu_started
    problem_file.write_text(write_problem(compiled.problem), encoding="utf-8")
    from hriplan.model.domain import domain_path

    planner = get_planner("builtin")  # imports the planner's modules outside the timing
    parse_started = time.perf_counter()
    domain = load_domain(domain_path())
    problem = load_problem(problem_file, domain)
    parsed_at = time.perf_counter()
    result = planner.solve(domain, problem, timeout=timeout)
    finished = time.perf_counter()
    valid = validate_plan(domain, problem, result.plan).valid if result.plan else None
    print(json.dumps({
        "compile": compiled_at - started,
        "compile_cpu": compile_cpu,
        "parse": parsed_at - parse_started,
        "ground": result.stats.times.get("ground"),
        "search": result.stats.times.get("search"),
        "parse_ground_search": finished - parse_started,
        "status": result.status.value,
        "plan_length": len(result.plan) if result.plan else None,
        "valid": valid,
        "objects": len(problem.objects),
        "ground_actions": result.stats.counts.get("ground_actions"),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }))


def measure_cli(domain_file: Path, problem_file: Path, timeout: float) -> None:
    """Run ``hriplan plan`` as a child of this fresh process; print its wall time and RSS."""
    started = time.perf_counter()
    run = subprocess.run(
        [sys.executable, "-m", "hriplan.cli.main", "plan", str(domain_file), str(problem_file),
         "--timeout", str(timeout)],
        capture_output=True, text=True, check=False,
    )
    elapsed = time.perf_counter() - started
    print(json.dumps({
        "cli_wall": elapsed,
        "cli_exit": run.returncode,
        "cli_peak_rss_mb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024,
    }))


def _json_of(command: list[str], limit: float) -> dict[str, Any]:
    """The JSON line a measuring subprocess prints; its whole group is killed past ``limit``."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=limit)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        raise RuntimeError(f"did not finish within {limit:g} s") from None
    lines = [line for line in stdout.splitlines() if line.startswith("{")]
    if process.returncode != 0 or not lines:
        raise RuntimeError(f"failed: {stderr.strip()[-300:]}")
    result: dict[str, Any] = json.loads(lines[-1])
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="10,100,1000")
    parser.add_argument("--timeout", type=float, default=120.0, help="planner timeout (s)")
    parser.add_argument("--limit", type=float, default=900.0,
                        help="wall-clock limit of each measuring subprocess (s)")
    parser.add_argument("--output", type=Path, default=RESULTS / "scaling")
    parser.add_argument("--child", nargs=2, type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--measure-cli", nargs=2, type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child[0], args.child[1], args.timeout)
        return 0
    if args.measure_cli:
        measure_cli(args.measure_cli[0], args.measure_cli[1], args.timeout)
        return 0

    from hriplan.model.domain import domain_path

    sizes = [int(size) for size in args.sizes.split(",")]
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="hriplan-scaling-") as tmp:
        folder = Path(tmp)
        for size in sizes:
            task_file = write_task(size, folder)
            problem_file = folder / f"scaling{size}.pddl"
            me = [sys.executable, str(Path(__file__).resolve()), "--timeout", str(args.timeout)]
            measured: dict[str, Any] = {"components": size}
            try:
                measured |= _json_of([*me, "--child", str(task_file), str(problem_file)],
                                     args.limit)
                measured |= _json_of([*me, "--measure-cli", str(domain_path()),
                                      str(problem_file)], args.limit)
            except RuntimeError as error:
                measured.setdefault("status", str(error))
            rows.append(measured)
            print(json.dumps(measured), file=sys.stderr, flush=True)

    header = ["components", "status / plan length", "valid", "compile", "compile CPU", "parse",
              "ground",
              "search", "parse+ground+search", "peak RSS (in-process)",
              "`hriplan plan` wall", "`hriplan plan` peak RSS"]
    def megabytes(value: float | None) -> str:
        return "–" if value is None else f"{value:.0f} MB"

    table = [[
        str(r["components"]), f"{r.get('status')} / {r.get('plan_length', '–')}",
        str(r.get("valid", "–")), seconds(r.get("compile")), seconds(r.get("compile_cpu")),
        seconds(r.get("parse")),
        seconds(r.get("ground")), seconds(r.get("search")),
        seconds(r.get("parse_ground_search")), megabytes(r.get("peak_rss_mb")),
        seconds(r.get("cli_wall")), megabytes(r.get("cli_peak_rss_mb")),
    ] for r in rows]
    command = "python bench/scaling.py " + " ".join(sys.argv[1:])
    lines = machine_header("Scaling with the number of components", command.strip())
    lines += [
        f"Questionnaires generated from {TEMPLATE_TASK.name}: intro + N copies of the "
        f"'{TEMPLATE_ITEM}' item + farewell.",
        "In-process columns come from one fresh process per size (compile = YAML task -> PDDL",
        "problem, wall clock; compile CPU = the same in CPU time, less sensitive to the load of",
        "the shared machine; parse = general domain + written problem). `hriplan plan` columns",
        "are the whole command on the written PDDL files (interpreter start-up and imports",
        "included).",
        "",
    ]
    lines += markdown_table(header, table)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.with_suffix(".md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    keys = ["components", "status", "plan_length", "valid", "objects", "ground_actions",
            "compile", "compile_cpu", "parse", "ground", "search", "parse_ground_search",
            "peak_rss_mb",
            "cli_wall", "cli_exit", "cli_peak_rss_mb"]
    write_csv(args.output.with_suffix(".csv"), keys, [[r.get(k) for k in keys] for r in rows])
    print(f"wrote {args.output.with_suffix('.md')} and .csv", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
