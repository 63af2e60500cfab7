"""Planner back ends behind one ``Planner`` interface, chosen by name.

``get_planner("builtin")`` is the embedded engine; ``"enhsp"`` and ``"kairos"`` run through
unified-planning (optional extra ``hriplan[planners]``); ``"cmd"`` runs an external planner
from a command template (``get_planner("cmd", template="ff -o {domain} -f {problem}")``).
"""

from __future__ import annotations

from typing import Any

from hriplan.errors import PlanningError
from hriplan.planner.api import Planner
from hriplan.planner.backends.external import ExternalCommandPlanner
from hriplan.planner.backends.unified import (
    UnifiedPlanningPlanner,
    to_unified_planning,
    validate_with_unified_planning,
)

__all__ = [
    "PLANNER_NAMES",
    "ExternalCommandPlanner",
    "UnifiedPlanningPlanner",
    "get_planner",
    "to_unified_planning",
    "validate_with_unified_planning",
]

UNIFIED_PLANNING_ENGINES = ("enhsp", "kairos")
PLANNER_NAMES = ("builtin", *UNIFIED_PLANNING_ENGINES, "cmd")


def get_planner(name: str, **options: Any) -> Planner:
    """The back end called ``name``; ``options`` go to its constructor.

    Raises ``PlanningError`` for an unknown name or a ``cmd`` planner without ``template``.
    """
    key = name.strip().lower()
    if key == "builtin":
        from hriplan.planner.builtin import BuiltinPlanner  # written alongside; import lazily

        planner: Planner = BuiltinPlanner(**options)
        return planner
    if key in UNIFIED_PLANNING_ENGINES:
        return UnifiedPlanningPlanner(
            key, params=options.get("params"), use_metric=bool(options.get("use_metric", False))
        )
    if key == "cmd":
        template = options.pop("template", None)
        if not template:
            raise PlanningError(
                "the cmd planner needs a command template",
                hint="e.g. --planner-cmd 'ff -o {domain} -f {problem}'",
            )
        return ExternalCommandPlanner(str(template), **options)
    raise PlanningError(
        f"unknown planner {name!r}",
        hint=f"choose one of: {', '.join(PLANNER_NAMES)}",
    )
