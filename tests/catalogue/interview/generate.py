"""Write interview problems: ``python generate.py NAME COMPONENTS ACTS [--unanswerable]``.

Each component has ACTS communicative acts; the second-to-last asks a question. The nominal
plan has 2 + COMPONENTS * (ACTS + 2) steps. With ``--unanswerable`` the last component needs
two responses but only asks once, so no plan exists.
"""

from __future__ import annotations

import sys


def interview_problem(name: str, components: int, acts: int, unanswerable: bool = False) -> str:
    """PDDL text of an interview problem with ``components`` x ``acts`` communicative acts."""
    if acts < 2:
        raise ValueError("each component needs at least two acts (a question and a closing)")
    comps = [f"q{i}" for i in range(1, components + 1)]
    act_names = {q: [f"{q}_a{j}" for j in range(acts)] for q in comps}
    init = ["(can_continue)", "(= (current_component) 0)", "(= (current_com_act) 0)",
            f"(= (number_of_components) {components})"]
    for position, q in enumerate(comps, start=1):
        required = 2 if unanswerable and position == components else 1
        init += [f"(= (component_position {q}) {position})",
                 f"(= (responses_received {q}) 0)",
                 f"(= (responses_required {q}) {required})",
                 f"(behavior_of_event {q} patient_absent call_patient)"]
        for j, act in enumerate(act_names[q]):
            init += [f"(belongs {act} {q})", f"(= (com_act_position {act}) {j})",
                     f"(= (repetitions {act}) 0)", f"(= (max_repetitions {act}) 2)"]
            if j == acts - 2:
                init.append(f"(requires_response {act})")
            if j == 0:
                init.append(f"(is_restoration_point {act})")
            if j == acts - 1:
                init.append(f"(last_act {act})")
    all_acts = " ".join(a for q in comps for a in act_names[q])
    lines = [
        f"(define (problem {name})",
        "  (:domain interview)",
        f"  (:objects {' '.join(comps)} - component {all_acts} - com_act",
        "            patient_absent - event call_patient - behavior)",
        "  (:init " + "\n         ".join(init) + ")",
        "  (:goal (interaction_finished)))",
    ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    sys.stdout.write(
        interview_problem(args[0], int(args[1]), int(args[2]), "--unanswerable" in sys.argv)
    )
