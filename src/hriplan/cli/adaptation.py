"""``hriplan experiment adaptation``: simulated patients with and without adaptation."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def adaptation_command(
    json_out: Annotated[Path, typer.Option("--json", help="Where to write the report.")] = Path(
        "adaptation.json"
    ),
    patients: Annotated[int, typer.Option(help="Simulated patients per trait.")] = 6,
    sessions: Annotated[int, typer.Option(help="Sessions per patient.")] = 4,
    seed: Annotated[int, typer.Option(help="Seed of the population.")] = 0,
    task: Annotated[str, typer.Option(help="Task to run.")] = "mmse",
    plots: Annotated[
        Path | None,
        typer.Option(help="Folder for plots (needs matplotlib); default: the JSON's folder."),
    ] = None,
) -> None:
    """Patients with hidden traits, several sessions each, with and without adaptation on
    the same seeds (runs locally): reductions with 95 % CIs and the admissibility checks."""
    from hriplan.errors import HriplanError
    from hriplan.experiments.adaptation import METRICS, run_adaptation, write_outputs

    if patients < 1 or sessions < 1:
        raise HriplanError(
            f"--patients {patients} --sessions {sessions}: nothing to run",
            hint="give at least one patient per trait and one session",
        )
    result = run_adaptation(
        task=task, patients_per_trait=patients, sessions=sessions, seed=seed,
        progress=lambda name: typer.echo(f"  done: {name}", err=True),
    )  # fmt: skip
    try:
        written = write_outputs(result, json_out, plots or json_out.parent)
    except OSError as error:
        raise HriplanError(
            f"--json {json_out}: cannot write it ({error.strerror or error})",
            hint="choose a writable path",
        ) from error
    for metric in METRICS:
        low, high = result[metric]["reduction_ci95"]
        plow, phigh = result[metric]["reduction_ci95_pooled"]
        typer.echo(f"{metric}: reduced {result[metric]['reduction']:.1%} [{low:.1%}, {high:.1%}]"
                   f" (pooled bootstrap [{plow:.1%}, {phigh:.1%}])")  # fmt: skip
    same = result["duration_same_items"]
    low, high = same["reduction_ci95"]
    typer.echo(f"duration, sessions reaching the same items ({same['sessions']}): reduced "
               f"{same['reduction']:.1%} [{low:.1%}, {high:.1%}]")  # fmt: skip
    for trait, figures in result["duration_by_trait"].items():
        low, high = figures["reduction_ci95"]
        typer.echo(f"  duration, {trait}: {figures['without_mean']:.0f} s -> "
                   f"{figures['with_mean']:.0f} s, reduced {figures['reduction']:.1%} "
                   f"[{low:.1%}, {high:.1%}]")  # fmt: skip
    typer.echo(f"consistent score changes: {result['consistent_score_changes']}, "
               f"item order changes: {result['item_order_changes']}")  # fmt: skip
    typer.echo("wrote " + ", ".join(map(str, written)))
    bad = result["consistent_score_changes"] or result["item_order_changes"]
    raise typer.Exit(1 if bad else 0)
