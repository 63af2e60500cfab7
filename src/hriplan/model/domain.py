"""The general HRI domain (``hri.pddl``), shipped as package data and parsed once."""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path

from hriplan.pddl.model import Domain

DOMAIN_PACKAGE = "hriplan.domain"
DOMAIN_FILE = "hri.pddl"


def domain_path() -> Path:
    """Path of the general domain file."""
    return Path(str(resources.files(DOMAIN_PACKAGE).joinpath(DOMAIN_FILE)))


def domain_text() -> str:
    """The general domain as PDDL text."""
    return domain_path().read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def load_general_domain() -> Domain:
    """The general domain, parsed once and cached (the model is immutable)."""
    from hriplan.pddl.parser import parse_domain

    path = domain_path()
    return parse_domain(path.read_text(encoding="utf-8"), file=str(path))
