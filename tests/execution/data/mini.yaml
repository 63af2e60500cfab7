# A small questionnaire for the execution tests: two closed items, one open item with a
# hint that must be correct, and few allowed failures so the corrective paths are short.
id: mini
title: {en: "Mini questionnaire", es: "Mini cuestionario"}
languages: [en, es]
max_failed_components: 2
components:
  - id: intro
    acts:
      - say: {en: "Hello, I will ask you three questions.", es: "Hola, le haré tres preguntas."}
  - id: eat
    acts:
      - say: {en: "First, about eating.", es: "Primero, sobre la comida."}
      - ask: {en: ["Can you eat alone?", "Do you eat on your own?"], es: "¿Puede comer solo?"}
        answer:
          type: option
          options:
            - {id: unable, text: {en: "No", es: "No"}, points: 0}
            - {id: independent, text: {en: "Yes", es: "Sí"}, points: 10}
      - say: {en: "Thank you.", es: "Gracias."}
  - id: walk
    acts:
      - ask: {en: "Can you walk alone?", es: "¿Puede caminar solo?"}
        answer:
          type: option
          options:
            - {id: unable, text: "No", points: 0}
            - {id: independent, text: {en: "Yes", es: "Sí"}, points: 15}
  - id: year
    acts:
      - ask: {en: "What year is it?", es: "¿En qué año estamos?"}
        answer: {type: year, correct: {today: year}, required: correct, points: 1}
        hint: {en: "Think of the last New Year's Eve.", es: "Piense en la última Nochevieja."}
  - id: bye
    acts:
      - say: {en: "Goodbye.", es: "Adiós."}
