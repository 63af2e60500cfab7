"""The type hierarchy of a domain and the objects of each type.

Shared by the parser (type checks), the validator (quantifiers, argument
types) and anyone who needs "all objects of type t" in declaration order.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from hriplan.pddl.model import OBJECT_TYPE, Domain, Problem, TypeDef, TypedName


class TypeHierarchy:
    """Supertype closure of declared types; ``object`` is the root of every type."""

    __slots__ = ("_ancestors", "_compatible", "_parents")

    def __init__(self, types: Iterable[TypeDef]) -> None:
        self._parents: dict[str, tuple[str, ...]] = {OBJECT_TYPE: ()}
        for type_def in types:
            self._parents[type_def.name] = type_def.parents
        self._ancestors: dict[str, frozenset[str]] = {}
        self._compatible: dict[tuple[tuple[str, ...], tuple[str, ...]], bool] = {}

    def __contains__(self, name: object) -> bool:
        return name in self._parents

    @property
    def names(self) -> tuple[str, ...]:
        """Every known type, ``object`` first, then in declaration order."""
        return tuple(self._parents)

    def ancestors(self, name: str) -> frozenset[str]:
        """``name``, its supertypes and ``object`` (a cycle simply stops the walk)."""
        cached = self._ancestors.get(name)
        if cached is not None:
            return cached
        seen: set[str] = set()
        pending = [name]
        while pending:
            current = pending.pop()
            if current in seen:
                continue
            seen.add(current)
            pending.extend(self._parents.get(current, ()))
        seen.add(OBJECT_TYPE)
        result = frozenset(seen)
        self._ancestors[name] = result
        return result

    def find_cycle(self) -> tuple[str, ...] | None:
        """A type that is its own strict supertype, as the path back to itself, or None."""
        for start in self._parents:
            stack: list[tuple[str, tuple[str, ...]]] = [
                (parent, (start,)) for parent in self._parents[start]
            ]
            visited: set[str] = set()
            while stack:
                current, path = stack.pop()
                if current == start:
                    return (*path, start)
                if current in visited:
                    continue
                visited.add(current)
                stack.extend((p, (*path, current)) for p in self._parents.get(current, ()))
        return None

    def is_subtype(self, name: str, of: str) -> bool:
        """True when every ``name`` is an ``of`` (reflexive)."""
        return of in self.ancestors(name)

    def compatible(self, object_types: tuple[str, ...], allowed: tuple[str, ...]) -> bool:
        """True when an object of ``object_types`` may fill a slot typed ``allowed``.

        With ``either`` on either side this is lenient: one object type below one
        allowed type suffices.
        """
        key = (object_types, allowed)
        cached = self._compatible.get(key)
        if cached is None:
            cached = self._compatible[key] = self._compute_compatible(object_types, allowed)
        return cached

    def _compute_compatible(self, object_types: Sequence[str], allowed: Sequence[str]) -> bool:
        return any(
            allowed_type in self.ancestors(object_type)
            for object_type in object_types
            for allowed_type in allowed
        )


def objects_by_type(
    hierarchy: TypeHierarchy, objects: Iterable[TypedName]
) -> dict[str, tuple[str, ...]]:
    """Every type mapped to its objects (subtypes included), in declaration order."""
    members: dict[str, list[str]] = {name: [] for name in hierarchy.names}
    for obj in objects:
        covered: set[str] = set()
        for object_type in obj.types:
            covered |= hierarchy.ancestors(object_type)
        for type_name in covered:
            members.setdefault(type_name, []).append(obj.name)
    return {name: tuple(names) for name, names in members.items()}


def objects_of_types(by_type: dict[str, tuple[str, ...]], types: Sequence[str]) -> tuple[str, ...]:
    """Objects of any of ``types`` (an ``either`` list), without duplicates, in order."""
    if len(types) == 1:
        return by_type.get(types[0], ())
    seen: dict[str, None] = {}
    for type_name in types:
        for name in by_type.get(type_name, ()):
            seen[name] = None
    return tuple(seen)


def problem_objects(domain: Domain, problem: Problem) -> tuple[TypedName, ...]:
    """The domain's constants followed by the problem's objects."""
    return domain.constants + problem.objects
