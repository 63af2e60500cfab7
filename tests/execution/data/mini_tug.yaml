# A short Get Up & Go for the execution tests: two detected stages.
id: mini_tug
title: Mini Get Up and Go
languages: [en]
components:
  - id: start
    acts:
      - do: "Please sit down on the chair."
        id: seated
        answer: {type: detection, max_seconds: 20}
  - id: walk
    acts:
      - do: "Stand up, walk to the line and come back."
        id: walked
        answer: {type: detection, max_seconds: 30}
  - id: bye
    acts:
      - say: "Thank you, that was all."
