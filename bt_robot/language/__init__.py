"""Reading and wording English, for hri (people's answers) and the reasoner (people's questions).

* :mod:`~bt_robot.language.matching`: words, singulars, the names an ontology's entities go by,
  exact and fuzzy mentions of them in text.
* :mod:`~bt_robot.language.questions`: :func:`parse_question` -> :class:`ParsedQuestion`.
* :mod:`~bt_robot.language.english`: plurals and lists ("knives", "a, b or c").
* :mod:`~bt_robot.language.times`: time phrases read ("this morning") and said ("2 hours ago").
* :mod:`~bt_robot.language.typed`: what a person typed, as the robot keeps it (no escapes,
  no control characters) and whether it reads as code.
* :mod:`~bt_robot.language.wording`: the reasoner's topics, examples and "did you mean" suggestions.

Pure functions of text and an :class:`~bt_robot.ontology.Ontology`; nothing here imports hri,
the KB or torch.
"""
