# A small task whose components exercise confirmation, alternative ways of asking (farewell),
# and an alternative component. Used by the corrective-action tests.
id: corrective
title: Corrective actions
languages: [en]
max_failed_components: 2
components:
  - id: intro
    acts:
      - say: Hello.
  - id: name
    confirm: true
    acts:
      - ask: What is your name?
        answer: {type: word}
      - say: Thanks.
  - id: pain
    acts:
      - ask: Do you have pain today?
        answer: {type: yes_no}
      - ask: Please touch yes or no on the screen.
        answer: {type: yes_no}
      - say: Thank you.
        farewell: true
  - id: mood
    acts:
      - ask: How is your mood, from one to five?
        answer: {type: number, min: 1, max: 5}
  - id: mood_tablet
    alternative_for: mood
    acts:
      - ask: Please touch a number from one to five on the screen.
        answer: {type: number, min: 1, max: 5}
  - id: bye
    acts:
      - say: Goodbye.
