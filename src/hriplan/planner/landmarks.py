"""Fact landmarks of a ground task and LAMA's landmark-count heuristic.

A *landmark* is a fact that every plan makes true at some point (Hoffmann, Porteous &
Sebastia 2004). They are found by Zhu & Givan's propagation over the delete relaxation
(as in Keyder, Richter & Helmert 2010): from the initial state, a fact's landmark set is

    LM(f) = {f}                                    for an initial fact,
    LM(f) = {f} ∪ ⋂ over achievers a of LM(a),     LM(a) = ⋃ over p in pre(a) of LM(p),

taken to its greatest fixpoint; the landmarks are the union of LM(g) over the goal facts.
Only positive fact preconditions are used (negative and numeric conditions are dropped:
that makes more actions possible, never fewer, so every landmark found is sound). ``l`` in
LM(``l'``) is a *natural ordering* (``l`` is true before ``l'`` first is).

*Disjunctive* landmarks come from the first achievers of a fact landmark, as in Richter,
Helmert & Westphal's method: when every first achiever (an achiever that can run before
the landmark first holds) has a precondition of the same predicate, the set of those
preconditions (at most ``_MAX_DISJUNCTION`` facts) is a landmark, greedy-necessarily
ordered before the landmark. A fact that is a precondition of every first achiever is a
greedy-necessary ordering too.

The landmark count of a state reached along a path (LAMA, Richter & Westphal 2010) is the
number of landmarks not *accepted* on the path yet plus the accepted ones that are false
and *required again*: a goal fact, or a landmark greedy-necessarily ordered before one not
accepted. A landmark is accepted in a state where it holds once every landmark ordered
before it was accepted in the parent. Accepted sets are bit masks over landmark indices.
"""

from __future__ import annotations

from hriplan.planner.task import GroundTask

_MAX_DISJUNCTION = 4
"""The largest disjunctive landmark kept (LAMA's limit)."""


class Landmarks:
    """The landmarks of a task (fact masks), their orderings, and the landmark count."""

    __slots__ = (
        "all_mask",
        "children_gn",
        "count",
        "goal_landmarks",
        "masks",
        "parents",
    )

    def __init__(
        self,
        masks: list[int],
        parents: list[int],
        children_gn: list[int],
        goal_landmarks: int,
    ) -> None:
        self.masks = masks
        """Per landmark: the facts of which one must hold (one bit for a fact landmark)."""
        self.parents = parents
        """Per landmark: the landmarks ordered before it (natural and greedy-necessary)."""
        self.children_gn = children_gn
        """Per landmark: the landmarks it is greedy-necessarily ordered before."""
        self.goal_landmarks = goal_landmarks
        """Landmarks that are goal facts (required again whenever they are false)."""
        self.count = len(masks)
        self.all_mask = (1 << self.count) - 1

    def initial(self, facts: int) -> int:
        """The landmarks accepted in the initial state: those true there with no parents."""
        accepted = 0
        masks = self.masks
        parents = self.parents
        for index in range(self.count):
            if facts & masks[index] and not parents[index]:
                accepted |= 1 << index
        return accepted

    def progress(self, parent_accepted: int, facts: int) -> int:
        """The accepted set of a state with ``facts`` reached from a parent with
        ``parent_accepted``: the parent's, plus every landmark true now whose parents
        the parent had accepted."""
        accepted = parent_accepted
        masks = self.masks
        parents = self.parents
        open_bits = self.all_mask & ~parent_accepted
        while open_bits:
            low = open_bits & -open_bits
            open_bits ^= low
            index = low.bit_length() - 1
            if facts & masks[index] and not parents[index] & ~parent_accepted:
                accepted |= low
        return accepted

    def value(self, accepted: int, facts: int) -> int:
        """Landmarks still to achieve: not accepted, or accepted, false and required again."""
        missing = self.all_mask & ~accepted
        return missing.bit_count() + self.required_again(accepted, facts).bit_count()

    def required_again(self, accepted: int, facts: int) -> int:
        """The accepted landmarks (a mask of indices) false now and needed again: goal
        facts, and those greedy-necessarily ordered before a landmark not accepted."""
        missing = self.all_mask & ~accepted
        masks = self.masks
        children = self.children_gn
        goals = self.goal_landmarks
        again = 0
        bits = accepted
        while bits:
            low = bits & -bits
            bits ^= low
            index = low.bit_length() - 1
            if not facts & masks[index] and (goals & low or children[index] & missing):
                again |= low
        return again

    def wanted_facts(self, accepted: int, facts: int) -> int:
        """Facts whose achievement makes progress: those of the landmarks that would be
        accepted if true now, and of the required-again ones (for preferred actions)."""
        missing = self.all_mask & ~accepted
        masks = self.masks
        parents = self.parents
        wanted = 0
        bits = missing
        while bits:
            low = bits & -bits
            bits ^= low
            index = low.bit_length() - 1
            if not parents[index] & missing:
                wanted |= masks[index]
        bits = self.required_again(accepted, facts)
        while bits:
            low = bits & -bits
            bits ^= low
            wanted |= masks[low.bit_length() - 1]
        return wanted & ~facts


def _achiever_table(task: GroundTask) -> tuple[list[int], list[int]]:
    """(precondition mask, add mask) per relaxed achiever: each action, and each disjunct
    of each of its conditional effects (with the action's precondition)."""
    pres: list[int] = []
    adds: list[int] = []
    for action in task.actions:
        pre = action.precondition.positive_mask
        pres.append(pre)
        adds.append(action.effect.add_mask)
        for conditional in action.conditional:
            if not conditional.add_mask:
                continue
            if not conditional.condition:
                pres.append(pre)
                adds.append(conditional.add_mask)
            for disjunct in conditional.condition:
                pres.append(pre | disjunct.positive_mask)
                adds.append(conditional.add_mask)
    return pres, adds


def _bits(mask: int) -> list[int]:
    found: list[int] = []
    while mask:
        low = mask & -mask
        mask ^= low
        found.append(low.bit_length() - 1)
    return found


def find_landmarks(task: GroundTask) -> Landmarks | None:
    """The task's landmarks, or None when it has none worth counting (no fact goal, or a
    goal fact unreachable even in the relaxation)."""
    n_facts = len(task.facts)
    if not task.goal:
        return None
    pres, adds = _achiever_table(task)
    n_achievers = len(pres)
    init = task.init.facts
    unreached = -1
    lm: list[int] = [unreached] * n_facts
    for fact in _bits(init):
        lm[fact] = 1 << fact
    pre_lists = [_bits(m) for m in pres]
    add_lists = [_bits(m) for m in adds]
    used_by: list[list[int]] = [[] for _ in range(n_facts)]
    for index, pre in enumerate(pre_lists):
        for fact in pre:
            used_by[fact].append(index)
    # the greatest fixpoint, by a queue of achievers to (re)visit, in index order
    queued = [True] * n_achievers
    queue: list[int] = list(range(n_achievers))
    position = 0
    while position < len(queue):
        index = queue[position]
        position += 1
        queued[index] = False
        through = 0
        reachable = True
        for fact in pre_lists[index]:
            found = lm[fact]
            if found == unreached:
                reachable = False
                break
            through |= found
        if not reachable:
            continue
        for fact in add_lists[index]:
            old = lm[fact]
            new = through | (1 << fact)
            if old != unreached:
                new &= old
            if new != old:
                lm[fact] = new
                for user in used_by[fact]:
                    if not queued[user]:
                        queued[user] = True
                        queue.append(user)
        if position > 4096 and position * 2 > len(queue):
            queue = queue[position:]
            position = 0
    # the goal: a fact is a landmark if it is one for every disjunct
    landmark_facts = -1
    goal_facts = -1
    for disjunct in task.goal:
        needed = 0
        for fact in disjunct.positive:
            if lm[fact] == unreached:
                needed = -1
                break
            needed |= lm[fact]
        if needed == -1:
            continue  # an unreachable disjunct contributes nothing
        landmark_facts &= needed
        goal_facts &= disjunct.positive_mask
    if landmark_facts in (-1, 0):
        return None
    if goal_facts == -1:
        goal_facts = 0
    fact_list = _bits(landmark_facts)
    index_of: dict[int, int] = {fact: i for i, fact in enumerate(fact_list)}
    masks: list[int] = [1 << fact for fact in fact_list]
    parents: list[int] = [0] * len(fact_list)
    for i, fact in enumerate(fact_list):
        for before in _bits(lm[fact] & landmark_facts & ~(1 << fact)):
            parents[i] |= 1 << index_of[before]
    children_gn: list[int] = [0] * len(fact_list)
    # first achievers of each landmark not initially true: reachable achievers that do not
    # need the landmark first
    achievers_of: list[list[int]] = [[] for _ in range(n_facts)]
    for index in range(n_achievers):
        for fact in add_lists[index]:
            if landmark_facts >> fact & 1 and not init >> fact & 1:
                achievers_of[fact].append(index)
    predicate_of = [atom.predicate for atom in task.facts]
    disjunctions: dict[int, list[int]] = {}  # fact mask -> the fact landmarks it precedes
    for i, fact in enumerate(fact_list):
        if init >> fact & 1:
            continue
        first: list[int] = []
        for index in achievers_of[fact]:
            through = 0
            reachable = True
            for p in pre_lists[index]:
                if lm[p] == unreached:
                    reachable = False
                    break
                through |= lm[p]
            if reachable and not through >> fact & 1:
                first.append(index)
        if not first:
            continue
        shared = -1
        for index in first:
            shared &= pres[index]
        for before in _bits(shared & landmark_facts):
            if before != fact:
                j = index_of[before]
                children_gn[j] |= 1 << i
                parents[i] |= 1 << j
        # disjunctive landmarks: one precondition of the same predicate in each achiever
        by_predicate: dict[str, int] = {}
        complete: dict[str, bool] = {}
        for index in first:
            seen_here: dict[str, int] = {}
            for p in pre_lists[index]:
                name = predicate_of[p]
                seen_here[name] = seen_here.get(name, 0) | (1 << p)
            for name in list(by_predicate):
                if name not in seen_here:
                    complete[name] = False
            if index == first[0]:
                for name, mask in seen_here.items():
                    by_predicate[name] = mask
                    complete[name] = True
            else:
                for name, mask in seen_here.items():
                    if name in by_predicate:
                        by_predicate[name] |= mask
        for name in sorted(by_predicate):
            mask = by_predicate[name]
            if not complete.get(name, False) or mask & landmark_facts:
                continue  # not in every achiever, or implied by a fact landmark
            if 1 < mask.bit_count() <= _MAX_DISJUNCTION:
                disjunctions.setdefault(mask, []).append(i)
    for mask in sorted(disjunctions):
        # ordered greedy-necessarily before the fact landmarks whose achievers gave it; one
        # true initially is accepted there (it has no parents)
        j = len(masks)
        masks.append(mask)
        parents.append(0)
        children_gn.append(0)
        for i in disjunctions[mask]:
            children_gn[j] |= 1 << i
            parents[i] |= 1 << j
    goal_landmarks = 0
    for i, fact in enumerate(fact_list):
        if goal_facts >> fact & 1:
            goal_landmarks |= 1 << i
    return Landmarks(masks, parents, children_gn, goal_landmarks)


def landmarks_for(task: GroundTask) -> Landmarks | None:
    """The task's landmarks, found once and kept in ``task.cache``."""
    key = "landmarks"
    if key in task.cache:
        cached = task.cache[key]
        return cached if isinstance(cached, Landmarks) else None
    made = find_landmarks(task)
    task.cache[key] = made if made is not None else False
    return made
