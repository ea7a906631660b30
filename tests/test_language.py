"""bt_robot.language took over parsing and wording from hri.matching and the reasoner: every
name is still importable from its old place, and is the same object."""

import inspect

import bt_robot.hri.matching as old_matching
import bt_robot.language.matching as matching
import bt_robot.language.questions as questions
import bt_robot.reasoner as reasoner


def _public(module):
    return {n for n, v in vars(module).items() if not n.startswith("_") and not inspect.ismodule(v)
            and getattr(v, "__module__", module.__name__) == module.__name__}


def test_every_public_name_of_matching_is_still_in_hri_matching():
    names = _public(matching) - {"annotations"}
    assert {"words", "singular", "NameIndex", "name_index", "find_mentions", "fuzzy_mention", "FILLER"} <= names
    for n in names:
        assert getattr(old_matching, n) is getattr(matching, n), n
    assert old_matching._CACHE is matching._CACHE  # bench_hri clears it


def test_the_reasoner_still_exports_the_question_parser():
    for n in questions.__all__:
        assert getattr(reasoner, n) is getattr(questions, n), n
    assert set(questions.__all__) <= set(reasoner.__all__)
    assert {"Reasoner", "ReasonerAnswer", "ROUTES"} <= set(reasoner.__all__)
