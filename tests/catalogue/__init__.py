"""The test catalogue: small PDDL problems with known solvability (see ``manifest.yaml``).

Use from a test: ``from catalogue import load_catalogue`` (the ``tests`` folder must be on
``sys.path``; importing ``tests/backends/backend_support.py`` puts it there) or load this
file by path.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ruamel.yaml import YAML

CATALOGUE_DIR = Path(__file__).resolve().parent
MANIFEST = CATALOGUE_DIR / "manifest.yaml"


@dataclass(frozen=True, slots=True)
class CatalogueEntry:
    """One catalogue problem and what is known about it."""

    name: str
    domain: Path
    problem: Path
    solvable: bool
    shortest_plan_length: int | None = None
    min_cost: float | None = None
    features: tuple[str, ...] = ()
    note: str = ""


def load_catalogue(manifest: Path = MANIFEST) -> list[CatalogueEntry]:
    """All catalogue entries, in manifest order; raises ValueError on a malformed manifest."""
    data = YAML(typ="safe").load(manifest.read_text(encoding="utf-8"))
    entries: list[CatalogueEntry] = []
    for name, spec in data["problems"].items():
        domain = manifest.parent / spec["domain"]
        problem = manifest.parent / spec["problem"]
        if not domain.is_file() or not problem.is_file():
            raise ValueError(f"{manifest}: {name}: missing {domain} or {problem}")
        if not isinstance(spec.get("solvable"), bool):
            raise ValueError(f"{manifest}: {name}: 'solvable' must be true or false")
        entries.append(
            CatalogueEntry(
                name=name,
                domain=domain,
                problem=problem,
                solvable=spec["solvable"],
                shortest_plan_length=spec.get("shortest_plan_length"),
                min_cost=spec.get("min_cost"),
                features=tuple(spec.get("features", ())),
                note=spec.get("note", ""),
            )
        )
    return entries


def solvable_entries() -> list[CatalogueEntry]:
    return [entry for entry in load_catalogue() if entry.solvable]


def unsolvable_entries() -> list[CatalogueEntry]:
    return [entry for entry in load_catalogue() if not entry.solvable]
