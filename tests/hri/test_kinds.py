"""Every registered kind of human can be made from a run's config, and the example one runs in a tree."""

import pytest

from bt_robot.config import RunConfig
from bt_robot.errors import UserError
from bt_robot.hri import HouseholdTruth, Human, make_yes_no
from bt_robot.hri.kinds import HUMANS, HumanSetup
from bt_robot.live import LiveState
from bt_robot.ontology import default_ontology

ONT = default_ontology()


@pytest.mark.parametrize("name", sorted(HUMANS))
def test_every_registered_kind_makes_a_human_from_the_run_config(name):
    config = RunConfig(human=name).validate()
    person = HUMANS[name].make(HumanSetup(HouseholdTruth(), ONT, config, LiveState()))
    try:
        assert isinstance(person, Human) and HUMANS[name].help
    finally:
        person.close()


def test_a_web_person_needs_the_live_view():
    with pytest.raises(UserError, match="--view"):
        HUMANS["web"].make(HumanSetup(HouseholdTruth(), ONT, RunConfig(human="web").validate(), None))


def test_an_unknown_kind_is_refused_with_the_known_ones():
    with pytest.raises(UserError, match="dont_know"):
        RunConfig(human="nobody").validate()


def test_the_dont_know_person_answers_i_dont_know_after_its_delay():
    person = HUMANS["dont_know"].make(HumanSetup(HouseholdTruth(), ONT, RunConfig(human="dont_know").validate()))
    person.ask(make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ONT), now=0.0)
    assert person.poll(0.5) is None and person.poll(1.0) == "I don't know" and person.poll(2.0) is None
