"""The Table 4 runner and its outputs, and a short campaign."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from hriplan.experiments.campaign import run_campaign
from hriplan.experiments.stats import mean, percentile, sd
from hriplan.experiments.table4 import CSV_COLUMNS, run_table4, write_outputs


def test_stats_helpers() -> None:
    assert mean([1, 2, 3]) == 2
    assert sd([2, 4, 4, 4, 5, 5, 7, 9]) == pytest.approx(2.138, abs=1e-3)
    assert sd([3.0]) == 0.0 and math.isnan(sd([]))
    assert percentile([1, 2, 3, 4, 5], 50) == 3
    assert percentile([0, 10], 95) == pytest.approx(9.5)


def test_table4_outputs(tmp_path: Path) -> None:
    table = run_table4(runs=3, tasks=("barthel", "no_such_task"))
    assert "no_such_task/builtin" in table.skipped
    assert len(table.runs) == 3
    run = table.runs[0]
    assert run.actions >= run.nominal_length > 50
    written = write_outputs(table, tmp_path)
    with (tmp_path / "table4.csv").open(encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert rows[1][0] == "barthel" and rows[1][1] == "builtin" and rows[1][2] == "3"
    text = (tmp_path / "table4.md").read_text(encoding="utf-8")
    assert "| Barthel | builtin | 3 | 3/3 |" in text and "123.5 ± 8.4" in text
    plots = written["plots"]
    if isinstance(plots, str):
        assert "matplotlib" in plots
    else:
        assert all(p.exists() and p.stat().st_size > 1000 for p in plots)


def test_short_campaign_with_injection_is_clean() -> None:
    report = run_campaign("barthel", 30, inject=0.05, validate_every=3, seed=100)
    assert report.crashes == 0, report.first_crash
    assert report.invalid_plans == 0, report.first_invalid
    assert report.bound_stops == 0
    assert report.plans_validated > 0
    assert sum(report.outcomes.values()) == 30
    assert "30 sessions" in report.summary()


@pytest.mark.slow
def test_soak_thousands_of_sessions_with_random_event_injection() -> None:
    report = run_campaign("barthel", 3000, inject=0.05, validate_every=20, seed=10_000)
    assert report.crashes == 0, report.first_crash
    assert report.invalid_plans == 0, report.first_invalid
    assert report.bound_stops == 0
    assert sum(report.outcomes.values()) == 3000
