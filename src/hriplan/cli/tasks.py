"""``hriplan task …`` (list, check, compile, schema) and ``hriplan domain``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

task_app = typer.Typer(
    name="task",
    help="Task files: list the shipped ones, check one, compile it to a PDDL problem.",
    no_args_is_help=True,
)


@task_app.command("list")
def list_command() -> None:
    """List the shipped tasks (usable by name wherever a task file is expected)."""
    from hriplan.model import list_tasks, load_task
    from hriplan.model.compiler import normalize_texts
    from hriplan.model.interaction import pick_text

    for name in list_tasks():
        task = load_task(name)
        title = pick_text(normalize_texts(task.title, task.languages), "en", 1)
        typer.echo(f"{name:<10} {title}  [{', '.join(task.languages)}]")


@task_app.command("check")
def check_command(
    task: Annotated[str, typer.Argument(help="A task file, or the name of a shipped task.")],
) -> None:
    """Check a task file; every problem names its YAML path and line, and how to fix it.

    Exit 0 when there is no error (warnings are printed), 1 when there are errors, 2 when the
    file cannot be read as a task at all.
    """
    from hriplan.model.checks import check_task
    from hriplan.model.loading import load_task_with_lines

    loaded, lines = load_task_with_lines(task)
    issues = check_task(loaded, lines=lines)
    for issue in issues:
        typer.echo(str(issue), err=issue.is_error)
    errors = sum(issue.is_error for issue in issues)
    warnings = len(issues) - errors
    summary = f"{loaded.source_file}: {errors} error(s), {warnings} warning(s)"
    if errors:
        typer.echo(summary, err=True)
        raise typer.Exit(1)
    typer.echo(summary if issues else f"{loaded.source_file}: ok")


@task_app.command("compile")
def compile_command(
    task: Annotated[str, typer.Argument(help="A task file, or the name of a shipped task.")],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Write the problem here (default: stdout)."),
    ] = None,
    lang: Annotated[str, typer.Option("--lang", help="Language of the session.")] = "en",
) -> None:
    """Compile a task to the PDDL problem for the general domain (see `hriplan domain`)."""
    from hriplan.model import compile_task

    compiled = compile_task(task, lang=lang)
    text = compiled.problem_text()
    if output is None:
        typer.echo(text, nl=False)
    else:
        output.write_text(text, encoding="utf-8")
        counts = (
            f"{len(compiled.interaction.nominal_components)} components, "
            f"{len(compiled.interaction.all_acts())} acts, {len(compiled.problem.objects)} objects"
        )
        typer.echo(f"wrote {output} ({counts})", err=True)


@task_app.command("schema")
def schema_command() -> None:
    """Print the task file's JSON Schema (for editors: completion and checking)."""
    from hriplan.model import task_json_schema

    typer.echo(json.dumps(task_json_schema(), indent=2, ensure_ascii=False))


def domain_command(
    path: Annotated[bool, typer.Option("--path", help="Print the file's path instead.")] = False,
) -> None:
    """Print the general HRI domain (one domain for every task)."""
    from hriplan.model import domain_path, domain_text

    typer.echo(str(domain_path()) if path else domain_text(), nl=path)


def register(app: typer.Typer) -> None:
    """Add ``task`` and ``domain`` to the ``hriplan`` command."""
    app.add_typer(task_app, name="task")
    app.command("domain")(domain_command)
