import itertools
import random
import time

import pytest

from bt_robot.config import RunConfig
from bt_robot.exam import Exam
from bt_robot.kb import KnowledgeBase
from bt_robot.kge import ContinualLearner, KGEConfig
from bt_robot.ontology import default_ontology
from bt_robot.sessions import SessionManager
from bt_robot.tree import RobotContext, TrainingWorker, build_tree

_ns = itertools.count()


@pytest.fixture
def make_robot(tmp_path):
    """Builds a tree over a fake world, a real in-memory KB and a tiny real embedding."""
    made = []

    def make(world, human, **cfg):
        # the tree's tests script the guess-first dialogue: least_known, unless a test names its rule
        config = RunConfig(**{"answer_timeout": 10.0, "facts_per_session": 2, "relation_rule": "least_known",
                              **cfg}).validate()
        onto = default_ontology()
        kb = KnowledgeBase.open(":memory:", onto)
        kb.begin_session(1)
        learner = ContinualLearner(KGEConfig(dim=8, epochs=2, patience=1, strategy="finetune", seed=0))
        learner.add_relations(sorted(onto.relations))
        learner.add_entities(sorted(onto.entities))
        lines = []
        ctx = RobotContext(config=config, ontology=onto, world=world, kb=kb, learner=learner, human=human,
                           trainer=TrainingWorker(), log=lines.append, namespace=f"/robot{next(_ns)}",
                           rng=random.Random(0))
        ctx.sessions = SessionManager(ctx, tmp_path, Exam((), (), (), 0, 0), known_true=[], use_valid=False)
        tree, bb = build_tree(ctx)
        made.append(ctx)
        ctx.lines = lines
        return ctx, tree, bb

    yield make
    for ctx in made:
        ctx.trainer.cancel()
        ctx.kb.close()


def tick(ctx, tree, n: int = 1, dt: float = 0.5):
    for _ in range(n):
        ctx.world.step(dt)
        tree.tick()
        if ctx.trainer.busy:  # let the training thread run: on a loaded machine a tight tick loop
            time.sleep(0.0005)  # starves it of the GIL and a wait counted in ticks runs out


def tick_until(ctx, tree, predicate, limit: int = 2000, dt: float = 0.5):
    for i in range(limit):
        tick(ctx, tree, 1, dt)
        if predicate():
            return i + 1
    raise AssertionError(f"condition not reached in {limit} ticks; tip {tree.tip().name if tree.tip() else None}")


def statuses(tree) -> dict[str, str]:
    return {n.name: n.status.value for n in tree.root.iterate()}


def memory_state(memory) -> dict:
    """What a DialogueMemory holds, to compare the live one with the one a resume rebuilds."""
    return {k: getattr(memory, k) for k in ("rejected", "undecided", "asked", "unanswerable", "complete", "dont_know",
                                            "retries", "retries_answered", "follow_ups", "follow_ups_new", "worth")}
