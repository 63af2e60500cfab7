# One item whose answer must be confirmed, for the response-change path.
id: mini_confirm
title: Mini confirmation
languages: [en]
components:
  - id: stairs
    confirm: true
    acts:
      - ask: "Can you climb stairs?"
        answer:
          type: option
          options:
            - {id: unable, text: "No", points: 0}
            - {id: independent, text: "Yes", points: 10}
  - id: bye
    acts:
      - say: "Goodbye."
