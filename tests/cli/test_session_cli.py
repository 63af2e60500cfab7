"""hriplan demo / run / replay / experiment, as a user runs them."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def _hriplan(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "hriplan.cli.main", *args],
        cwd=REPO, capture_output=True, text=True, timeout=timeout,
    )  # fmt: skip


def test_demo_runs_a_barthel_session_end_to_end(tmp_path: Path) -> None:
    journal = tmp_path / "demo.jsonl"
    done = _hriplan("demo", "--journal", str(journal))
    assert done.returncode == 0, done.stderr
    assert "ROBOT:" in done.stdout and "PATIENT:" in done.stdout
    assert "completed" in done.stdout
    replayed = _hriplan("replay", str(journal))
    assert replayed.returncode == 0, replayed.stdout + replayed.stderr
    assert "same result" in replayed.stdout


def test_run_in_spanish_and_unknown_task(tmp_path: Path) -> None:
    mini = str(REPO / "tests" / "execution" / "data" / "mini.yaml")
    done = _hriplan("run", mini, "--lang", "es", "--seed", "3", "--no-journal")
    assert done.returncode in (0, 1), done.stderr
    assert "¿Puede comer solo?" in done.stdout
    missing = _hriplan("run", "no_such_task", "--no-journal")
    assert missing.returncode == 2
    assert "Traceback" not in missing.stderr and "no_such_task" in missing.stderr


def test_experiment_table4_writes_the_csv(tmp_path: Path) -> None:
    done = _hriplan(
        "experiment", "table4", "--runs", "1", "--task", "barthel", "--out", str(tmp_path)
    )
    assert done.returncode == 0, done.stderr
    with (tmp_path / "table4.csv").open(encoding="utf-8") as handle:
        header = next(csv.reader(handle))
    assert header[:3] == ["task", "planner", "runs"] and header[-1] == "response_ms_p95"
    assert "| Barthel | builtin | 1 | 1/1 |" in done.stdout
