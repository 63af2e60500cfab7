"""The PDDL 2.1 language: lifted model, parser (text -> model), writer (model -> text)."""
