"""The conceptual interaction model, task files, checks, and the compiler to PDDL.

Public API: ``load_task``, ``check_task``, ``compile_task``, ``list_tasks``,
``load_general_domain``, ``domain_path``, ``judge_answer`` and the types they return.
"""

from hriplan.model.attributes import (
    ATTRIBUTE_KIND,
    ATTRIBUTES,
    EXTERNAL_FUNCTIONS,
    EXTERNAL_PREDICATES,
    PERCEPT_FACTS,
    Attribute,
    AttributeKind,
    FactUpdate,
    PerceptKind,
)
from hriplan.model.checks import TaskIssue, check_task
from hriplan.model.compiler import CompiledTask, build_problem, compile_task, resolve_interaction
from hriplan.model.domain import domain_path, domain_text, load_general_domain
from hriplan.model.interaction import Behavior, CommunicativeAct, Component, Event, Interaction
from hriplan.model.judge import AnswerContext, Judgement, judge_answer
from hriplan.model.loading import list_tasks, load_task, parse_task_text
from hriplan.model.taskfile import TaskFile, task_json_schema

__all__ = [
    "ATTRIBUTES",
    "ATTRIBUTE_KIND",
    "EXTERNAL_FUNCTIONS",
    "EXTERNAL_PREDICATES",
    "PERCEPT_FACTS",
    "AnswerContext",
    "Attribute",
    "AttributeKind",
    "Behavior",
    "CommunicativeAct",
    "CompiledTask",
    "Component",
    "Event",
    "FactUpdate",
    "Interaction",
    "Judgement",
    "PerceptKind",
    "TaskFile",
    "TaskIssue",
    "build_problem",
    "check_task",
    "compile_task",
    "domain_path",
    "domain_text",
    "judge_answer",
    "list_tasks",
    "load_general_domain",
    "load_task",
    "parse_task_text",
    "resolve_interaction",
    "task_json_schema",
]
