; The general domain for robot-driven human-robot interaction (one domain, every task).
;
; Conceptual model of the paper (section 3.1, Tables 1-3): an interaction is an ordered list of
; components, each an ordered list of communicative acts; events and behaviours relate to them.
; Attributes are of three kinds, which the execution monitor relies on:
;   definition  static facts written by the task compiler, never changed;
;   internal    changed only by the effects of these actions;
;   external    overwritten by the monitor from what the robot senses
;               (can_continue, waiting_for_response, waiting_for_confirmation,
;                response_change_required, waiting_for_response_change,
;                response_received, response_is_plausible, response_is_correct, detected_event).
; The nominal flow assumes everything goes well; corrective actions bring the interaction back
; to it after the sensed state differs (paper section 3.2). The actions `communicate` and
; `handle-event-and-resume` follow the paper's Figures 5 and 6.
; Extensions to the paper's attribute tables are marked "(ext)" below and in docs/domain.md.

(define (domain hri)
  (:requirements :typing :fluents :conditional-effects :negative-preconditions)
  (:types component com_act event behavior - object
          directive_act hint_act - com_act
          interrupt_event skip_event response_failed_event max_failed_components_event - event
          component_failed_event - skip_event)
  ; directive_act: the paper's directive acts (a response is expected); hint_act: a hint of one.
  ; The event kinds are the model's standard events. Subtypes only narrow parameters.

  (:predicates
    ; --- definition: component (Table 1)
    (requires_confirmation ?q - component)
    (has_alternative ?q - component)
    (alternative ?q - component ?a - component)
    (has_restoration_points ?q - component)
    (has_hints ?q - component)
    (behavior_of_event ?q - component ?e - event ?b - behavior)
    ; --- definition: communicative act (Table 1)
    (belongs ?l - com_act ?q - component)
    (is_last_of_component ?l - com_act)
    (is_1st_component_farewell ?l - com_act)
    (is_restoration_point ?l - com_act)
    (requires_behavior ?l - com_act)
    (behavior_of_act ?l - com_act ?b - behavior)                          ; (ext) which behaviour
    (requires_response ?l - com_act)
    (requires_plausible_response ?l - com_act)
    (requires_correct_response ?l - com_act)
    (hint ?l - com_act ?h - com_act)
    (has_hint ?l - com_act)                                               ; (ext) act-level has_hints
    (response_failed_behavior ?l - com_act ?e - event ?b - behavior)
    ; --- internal (Table 2)
    (interaction_configured)
    (interaction_finished)
    (current_restoration_point ?l - com_act)
    (component_finished ?q - component)
    (component_failed ?q - component)
    (confirmation_pending ?q - component)                                 ; (ext)
    (call_supervisor)                                                     ; (ext) annotate the end
    ; --- external (Table 3)
    (can_continue)
    (waiting_for_response)
    (waiting_for_confirmation)
    (response_change_required)
    (waiting_for_response_change)
    (response_received ?q - component)
    (response_is_plausible ?q - component)
    (response_is_correct ?q - component)
    (detected_event ?e - event))

  (:functions
    ; definition
    (components)
    (max_failed_components)
    (component_position ?q - component)
    (responses_required ?q - component)
    (max_failed_responses ?q - component)
    (com_act_position ?l - com_act)
    (max_repetitions ?l - com_act)
    (component_step ?q - component)                                     ; (ext) to the next
    ; internal
    (current_component)
    (current_com_act)
    (failed_components)
    (number_failed_responses ?q - component)
    (responses_received ?q - component)
    (repetitions ?l - com_act))

  ; ===================================================================== nominal flow

  (:action configure-interaction
    :parameters ()
    :precondition (and (can_continue) (not (interaction_configured)))
    :effect (interaction_configured))

  ; Paper, Figure 5.
  (:action communicate
    :parameters (?q - component ?l - com_act)
    :precondition
    (and
      (can_continue)
      (interaction_configured)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (< (repetitions ?l) (max_repetitions ?l))
      (not (requires_behavior ?l))
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (waiting_for_confirmation)))
    :effect
    (and
      (increase (repetitions ?l) 1)
      (when (is_restoration_point ?l)
        (current_restoration_point ?l))
      (when (requires_response ?l)
        (waiting_for_response))
      (when (not (requires_response ?l))
        (increase (current_com_act) 1))))

  ; The same as communicate, for an act that runs a behaviour (show a video, adopt a pose).
  (:action communicate-and-execute-behavior
    :parameters (?q - component ?l - com_act ?b - behavior)
    :precondition
    (and
      (can_continue)
      (interaction_configured)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (< (repetitions ?l) (max_repetitions ?l))
      (requires_behavior ?l)
      (behavior_of_act ?l ?b)
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (waiting_for_confirmation)))
    :effect
    (and
      (increase (repetitions ?l) 1)
      (when (is_restoration_point ?l)
        (current_restoration_point ?l))
      (when (requires_response ?l)
        (waiting_for_response))
      (when (not (requires_response ?l))
        (increase (current_com_act) 1))))

  ; Listen. The low level judges the answer at once; the monitor overwrites response_received,
  ; response_is_plausible and response_is_correct from that judgement (the effects below are
  ; the nominal expectation).
  (:action receive-response
    :parameters (?q - component ?l - directive_act)
    :precondition
    (and
      (can_continue)
      (interaction_configured)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (requires_response ?l)
      (waiting_for_response)
      (not (response_received ?q)))
    :effect
    (and
      (not (waiting_for_response))
      (response_received ?q)
      (response_is_plausible ?q)
      (response_is_correct ?q)))

  ; Accept a plausible response; drop an implausible one (the act is then asked again or fails)
  ; unless a hint can still be given (validate-plausibility-and-hint).
  (:action validate-response-plausability
    :parameters (?q - component ?l - directive_act)
    :precondition
    (and
      (can_continue)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (requires_plausible_response ?l)
      (not (requires_correct_response ?l))
      (response_received ?q))
    :effect
    (and
      (when (response_is_plausible ?q)
        (and (increase (responses_received ?q) 1)
             (increase (current_com_act) 1)
             (not (response_received ?q))
             (not (response_is_plausible ?q))
             (not (response_is_correct ?q))))
      (when (and (not (response_is_plausible ?q)) (not (has_hint ?l)))
        (and (not (response_received ?q))
             (not (response_is_correct ?q))))
      (when (and (not (response_is_plausible ?q)) (>= (repetitions ?l) (max_repetitions ?l)))
        (and (not (response_received ?q))
             (not (response_is_correct ?q))))))

  ; Accept a correct response; drop a wrong one unless a hint can still be given.
  (:action validate-response-correctness
    :parameters (?q - component ?l - directive_act)
    :precondition
    (and
      (can_continue)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (requires_correct_response ?l)
      (response_received ?q))
    :effect
    (and
      (when (response_is_correct ?q)
        (and (increase (responses_received ?q) 1)
             (increase (current_com_act) 1)
             (not (response_received ?q))
             (not (response_is_plausible ?q))
             (not (response_is_correct ?q))))
      (when (and (not (response_is_correct ?q)) (not (has_hint ?l)))
        (and (not (response_received ?q))
             (not (response_is_plausible ?q))))
      (when (and (not (response_is_correct ?q)) (>= (repetitions ?l) (max_repetitions ?l)))
        (and (not (response_received ?q))
             (not (response_is_plausible ?q))))))

  (:action offer-confirmation
    :parameters (?q - component)
    :precondition
    (and
      (can_continue)
      (interaction_configured)
      (= (component_position ?q) (current_component))
      (confirmation_pending ?q)
      (>= (responses_received ?q) (responses_required ?q))
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (waiting_for_confirmation))
      (not (response_change_required))
      (not (waiting_for_response_change)))
    :effect (waiting_for_confirmation))

  ; The monitor sets response_change_required when the recipient does not confirm.
  (:action receive-confirmation
    :parameters (?q - component)
    :precondition
    (and
      (can_continue)
      (= (component_position ?q) (current_component))
      (confirmation_pending ?q)
      (waiting_for_confirmation))
    :effect
    (and
      (not (waiting_for_confirmation))
      (not (confirmation_pending ?q))))

  (:action end-component-interaction
    :parameters (?q - component ?l - com_act)
    :precondition
    (and
      (can_continue)
      (interaction_configured)
      (belongs ?l ?q)
      (is_last_of_component ?l)
      (= (component_position ?q) (current_component))
      (= (current_com_act) (+ (com_act_position ?l) 1))
      (>= (responses_received ?q) (responses_required ?q))
      (< (number_failed_responses ?q) (max_failed_responses ?q))
      (< (failed_components) (max_failed_components))
      (not (component_failed ?q))
      (not (confirmation_pending ?q))
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (waiting_for_confirmation))
      (not (response_change_required))
      (not (waiting_for_response_change)))
    :effect
    (and
      (component_finished ?q)
      (increase (current_component) (component_step ?q))
      (assign (current_com_act) 0)))

  (:action finish-interaction-ok
    :parameters (?q - component)
    :precondition
    (and
      (can_continue)
      (interaction_configured)
      (not (interaction_finished))
      (= (component_position ?q) (- (components) 1))
      (>= (current_component) (components))
      (not (call_supervisor)))
    :effect (interaction_finished))

  ; ===================================================================== control

  ; Jump to the component's farewell once enough responses are in (alternative ways unused).
  (:action prepare-component-farewell
    :parameters (?q - component ?l - com_act)
    :precondition
    (and
      (can_continue)
      (interaction_configured)
      (belongs ?l ?q)
      (is_1st_component_farewell ?l)
      (= (component_position ?q) (current_component))
      (< (current_com_act) (com_act_position ?l))
      (>= (responses_received ?q) (responses_required ?q))
      (not (waiting_for_response))
      (not (response_received ?q)))
    :effect (assign (current_com_act) (com_act_position ?l)))

  ; ===================================================================== corrective actions

  ; Change of response: the recipient did not confirm.
  (:action offer-response-change
    :parameters (?q - component)
    :precondition
    (and
      (can_continue)
      (= (component_position ?q) (current_component))
      (response_change_required)
      (not (waiting_for_response_change)))
    :effect
    (and
      (not (response_change_required))
      (waiting_for_response_change)))

  (:action receive-changed-response
    :parameters (?q - component)
    :precondition
    (and
      (can_continue)
      (= (component_position ?q) (current_component))
      (waiting_for_response_change))
    :effect (not (waiting_for_response_change)))

  ; Hints: the response is not plausible / not correct and the act can still be repeated.
  (:action validate-plausibility-and-hint
    :parameters (?q - component ?l - directive_act ?h - hint_act)
    :precondition
    (and
      (can_continue)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (requires_plausible_response ?l)
      (not (requires_correct_response ?l))
      (hint ?l ?h)
      (response_received ?q)
      (not (response_is_plausible ?q))
      (< (repetitions ?l) (max_repetitions ?l)))
    :effect
    (and
      (not (response_received ?q))
      (not (response_is_correct ?q))))

  (:action validate-correction-and-hint
    :parameters (?q - component ?l - directive_act ?h - hint_act)
    :precondition
    (and
      (can_continue)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (requires_correct_response ?l)
      (hint ?l ?h)
      (response_received ?q)
      (not (response_is_correct ?q))
      (< (repetitions ?l) (max_repetitions ?l)))
    :effect
    (and
      (not (response_received ?q))
      (not (response_is_plausible ?q))))

  ; Response failed: the act was repeated its maximum number of times without a usable answer.
  (:action raise-response-failed-event
    :parameters (?q - component ?l - directive_act ?e - response_failed_event)
    :precondition
    (and
      (can_continue)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (requires_response ?l)
      (>= (repetitions ?l) (max_repetitions ?l))
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (detected_event ?e)))
    :effect (detected_event ?e))

  ; Run the act's response-failed behaviour and go on with the next act.
  (:action handle-wrong-response
    :parameters (?q - component ?l - directive_act ?e - response_failed_event ?b - behavior)
    :precondition
    (and
      (can_continue)
      (belongs ?l ?q)
      (= (component_position ?q) (current_component))
      (= (com_act_position ?l) (current_com_act))
      (detected_event ?e)
      (response_failed_behavior ?l ?e ?b))
    :effect
    (and
      (not (detected_event ?e))
      (increase (number_failed_responses ?q) 1)
      (increase (current_com_act) 1)))

  ; Component failed: its acts ran out before enough responses were obtained.
  (:action raise-component-failed-event-no-response
    :parameters (?q - component ?l - com_act ?e - component_failed_event)
    :precondition
    (and
      (can_continue)
      (belongs ?l ?q)
      (is_last_of_component ?l)
      (= (component_position ?q) (current_component))
      (= (current_com_act) (+ (com_act_position ?l) 1))
      (< (responses_received ?q) (responses_required ?q))
      (< (number_failed_responses ?q) (max_failed_responses ?q))
      (not (component_failed ?q))
      (not (detected_event ?e)))
    :effect
    (and
      (component_failed ?q)
      (detected_event ?e)
      (increase (failed_components) 1)))

  ; Component failed: too many of its responses failed (acts repeated to their maximum).
  (:action raise-component-failed-event-max-repetitions
    :parameters (?q - component ?e - component_failed_event)
    :precondition
    (and
      (can_continue)
      (= (component_position ?q) (current_component))
      (>= (number_failed_responses ?q) (max_failed_responses ?q))
      (not (component_failed ?q))
      (not (detected_event ?e)))
    :effect
    (and
      (component_failed ?q)
      (detected_event ?e)
      (increase (failed_components) 1)))

  ; Skip the current component (it failed, or the recipient asked to skip it): go on with the
  ; next one and call the supervisor at the end.
  (:action skip-component
    :parameters (?q - component ?e - skip_event ?b - behavior)
    :precondition
    (and
      (interaction_configured)
      (= (component_position ?q) (current_component))
      (detected_event ?e)
      (behavior_of_event ?q ?e ?b)
      (not (has_alternative ?q))
      (< (failed_components) (max_failed_components)))
    :effect
    (and
      (not (detected_event ?e))
      (can_continue)
      (call_supervisor)
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (waiting_for_confirmation))
      (not (response_change_required))
      (not (waiting_for_response_change))
      (increase (current_component) (component_step ?q))
      (assign (current_com_act) 0)))

  ; Instead of skipping a component that has an alternative, go on with the alternative. An
  ; alternative sits half-way between its original and the next component (position p + 0.5,
  ; component_step 0.5), so that finishing or skipping it goes on with the next component.
  (:action switch-to-alternative-component
    :parameters (?q - component ?a - component ?e - skip_event ?b - behavior)
    :precondition
    (and
      (interaction_configured)
      (= (component_position ?q) (current_component))
      (detected_event ?e)
      (behavior_of_event ?q ?e ?b)
      (alternative ?q ?a)
      (not (component_failed ?a))
      (< (failed_components) (max_failed_components)))
    :effect
    (and
      (not (detected_event ?e))
      (can_continue)
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (waiting_for_confirmation))
      (not (response_change_required))
      (not (waiting_for_response_change))
      (assign (current_component) (component_position ?a))
      (assign (current_com_act) 0)))

  ; Too many failed components: run the event's behaviour and end the interaction.
  (:action raise-max-component-failed-event
    :parameters (?q - component ?e - max_failed_components_event ?b - behavior)
    :precondition
    (and
      (interaction_configured)
      (= (component_position ?q) (current_component))
      (>= (failed_components) (max_failed_components))
      (behavior_of_event ?q ?e ?b)
      (not (detected_event ?e)))
    :effect
    (and
      (detected_event ?e)
      (call_supervisor)
      (can_continue)
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (waiting_for_confirmation))
      (assign (current_component) (components))
      (assign (current_com_act) 0)))

  ; Paper, Figure 6: run the event's behaviour and continue from where the interaction was.
  (:action handle-event-and-resume
    :parameters (?q - component ?e - interrupt_event ?b - behavior)
    :precondition
    (and
      (not (can_continue))
      (detected_event ?e)
      (behavior_of_event ?q ?e ?b)
      (= (component_position ?q) (current_component))
      (not (has_restoration_points ?q)))
    :effect
    (and
      (can_continue)
      (not (detected_event ?e))))

  ; Run the event's behaviour and go back to a current restoration point of the component: the
  ; act is said again from its first phrasing. (Non-directive acts after it are said again too:
  ; the act pointer only moves forward otherwise, so their max_repetitions bounds restorations.)
  (:action handle-event-and-go-back
    :parameters (?q - component ?e - interrupt_event ?b - behavior ?l - com_act)
    :precondition
    (and
      (not (can_continue))
      (detected_event ?e)
      (behavior_of_event ?q ?e ?b)
      (= (component_position ?q) (current_component))
      (has_restoration_points ?q)
      (belongs ?l ?q)
      (current_restoration_point ?l))
    :effect
    (and
      (can_continue)
      (not (detected_event ?e))
      (not (waiting_for_response))
      (not (response_received ?q))
      (not (response_is_plausible ?q))
      (not (response_is_correct ?q))
      (not (waiting_for_confirmation))
      (assign (current_com_act) (com_act_position ?l))
      (assign (repetitions ?l) 0)))

  (:action finish-interaction-call-supervisor
    :parameters (?q - component)
    :precondition
    (and
      (interaction_configured)
      (not (interaction_finished))
      (= (component_position ?q) (- (components) 1))
      (>= (current_component) (components))
      (call_supervisor))
    :effect (interaction_finished))
)
