"""Asking the human (phase B and C of the method) and the three kinds of human.

* :mod:`~bt_robot.hri.questions`: :class:`Question` and its makers (yes/no, open, check-back).
* :mod:`~bt_robot.hri.answers`: :func:`parse_answer` -> :class:`ParsedAnswer`.
* :mod:`~bt_robot.hri.human`: the :class:`Human` protocol (ask, poll, close; never blocks).
* :mod:`~bt_robot.hri.simulated`, :mod:`~bt_robot.hri.terminal`, :mod:`~bt_robot.hri.web`:
  the three humans; :mod:`~bt_robot.hri.truth`: what the simulated one believes.
"""

from bt_robot.hri.answers import ANSWER_KINDS, ParsedAnswer, parse_answer, parse_correction
from bt_robot.hri.human import Human
from bt_robot.hri.questions import Question, make_check_back, make_open, make_yes_no, say_back
from bt_robot.hri.simulated import SimAnswer, SimulatedHuman
from bt_robot.hri.terminal import TerminalHuman
from bt_robot.hri.truth import HouseholdTruth
from bt_robot.hri.web import WebHuman

__all__ = [
    "ANSWER_KINDS", "HouseholdTruth", "Human", "ParsedAnswer", "Question", "SimAnswer", "SimulatedHuman",
    "TerminalHuman", "WebHuman", "make_check_back", "make_open", "make_yes_no", "parse_answer", "parse_correction", "say_back",
]
