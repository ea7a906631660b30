"""The parts of a robot's run, one builder each: what :meth:`bt_robot.robot.RobotRun.open` puts
together (the settings checked, the world, the KB, the exams, the embedding, the household, the
tree's context and the tree), each callable and testable alone."""

from __future__ import annotations

import dataclasses
import random
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from bt_robot.config import RunConfig
from bt_robot.kge.triples import load_tsv
from bt_robot.paths import THOR_U_DIR

if TYPE_CHECKING:  # pragma: no cover
    import py_trees

    from bt_robot.exam import Exam
    from bt_robot.hri.household import Household
    from bt_robot.hri.truth import HouseholdTruth
    from bt_robot.kb import KnowledgeBase
    from bt_robot.kge import ContinualLearner, KGEConfig
    from bt_robot.live import LiveState
    from bt_robot.ontology import Ontology
    from bt_robot.tree import RobotContext
    from bt_robot.world.api import World, WorldConfig
    from bt_robot.world.scene import SceneSpec

Triple = tuple[str, str, str]


@dataclasses.dataclass(frozen=True)
class Settings:
    """What a run's config gives, checked before the run directory is touched."""

    scene_path: Path
    spec: SceneSpec
    world: WorldConfig
    kge: KGEConfig


def checked_settings(config: RunConfig) -> Settings:
    """The tree's names, the scene, the ``[world]`` and ``[kge]`` tables, each checked (a UserError
    naming what is wrong); nothing is written."""
    from bt_robot.tree.context import check_settings
    from bt_robot.world import load_scene
    from bt_robot.world.config import world_config
    from bt_robot.world.scene import resolve_scene

    check_settings(config)
    scene_path = resolve_scene(config.scene)
    spec = load_scene(scene_path)
    wcfg = world_config(config.world, seed=config.seed)
    return Settings(scene_path, spec, wcfg, robot_kge_config(config))


ROBOT_REPLAY_PER_EPOCH = 0
"""A robot session replays its whole buffer every epoch (``[kge] replay_per_epoch`` 0), where the
library's continual default samples 600 of it: a robot's buffer is the prior and what it was
told, under 1,000 triples, and with a sample of 600 a run ended 0.025 below offline training on
the same facts on tuning seeds 1-8; with the whole buffer 0.001 above (docs/robot.md)."""


ROBOT_ENSEMBLE = 3
"""A robot's embedding is an ensemble of three (``[kge] ensemble`` 3), where the library's default
is one model: on tuning seeds 1-8 three members lifted the home exam by 0.035 before any question
and by 0.022 ± 0.012 after six sessions (paired), at about twice a run's seconds (docs/robot.md)."""


def robot_kge_config(config: RunConfig) -> KGEConfig:
    """The embedding settings of a robot run: its ``[kge]`` table, with the session's epochs
    (``run.session_epochs``, the one place they are set, the prior session's too), the run's
    seed, :data:`ROBOT_REPLAY_PER_EPOCH` and :data:`ROBOT_ENSEMBLE` where the table does not say."""
    from bt_robot.kge import KGEConfig

    kcfg = dict(config.kge)
    kcfg.setdefault("epochs", config.session_epochs)
    kcfg.setdefault("seed", config.seed)
    kcfg.setdefault("replay_per_epoch", ROBOT_REPLAY_PER_EPOCH)
    kcfg.setdefault("ensemble", ROBOT_ENSEMBLE)
    return KGEConfig.from_dict(kcfg)


def prior_subset(triples: list, share: float) -> list:
    """A stable share of the prior's triples (the same for every seed and run: a hash of each
    triple decides); ``share`` 1 keeps them all."""
    from bt_robot.stable import stable_fraction

    if share >= 1.0:
        return list(triples)
    return [t for t in triples if stable_fraction("|".join(t)) < share]


def household_graph() -> dict[str, list[Triple]]:
    """The household graph's (THOR_U's) train, valid and test splits."""
    return {split: load_tsv(THOR_U_DIR / f"{split}.tsv") for split in ("train", "valid", "test")}


def build_exams(spec: SceneSpec, config: RunConfig, thor: dict[str, list[Triple]], folder: Path,
                resume: bool = False) -> tuple[Exam, list[Triple]]:
    """The run's exams (bt_robot.exam), drawn and written to ``folder`` or, on a resume, read back
    from it (:func:`bt_robot.exam.open_exam`), and the prior triples the robot knows (empty without
    a general prior)."""
    from bt_robot.exam import open_exam

    prior = prior_subset(thor["train"], config.prior_share) if config.prior_knowledge.general else []
    exam = open_exam(folder, resume, {o.cls for o in spec.objects}, spec.class_facts(), thor["train"], thor["valid"],
                     thor["test"], prior, config.exam_share, config.seed)
    return exam, prior


def open_kb(run_dir: Path, ontology: Ontology) -> KnowledgeBase:
    """The run's knowledge base, on disk in ``run_dir/kb`` (made when new)."""
    from bt_robot.kb import KnowledgeBase

    return KnowledgeBase.open(run_dir / "kb", ontology)


def build_learner(kge: KGEConfig, ontology: Ontology, latest: Path | None,
                  log: Callable[[str], None]) -> ContinualLearner:
    """The embedding: the checkpoint ``latest`` when there is one (a damaged file: a one-line
    error naming it), else a new one of ``kge``; it knows every relation and entity of the ontology."""
    from bt_robot.integrity import load_checkpoint
    from bt_robot.kge import ContinualLearner

    if latest is not None:
        learner = load_checkpoint(latest)
        log(f"model: resumed {latest.name} ({len(learner.entities)} entities)")
    else:
        learner = ContinualLearner(kge)
    learner.add_relations(sorted(ontology.relations))
    learner.add_entities(sorted(ontology.entities))
    return learner


def build_world(spec: SceneSpec, world: WorldConfig) -> World:
    """The simulated apartment (SAPIEN, or the geometric world without rendering)."""
    from bt_robot.world import make_world

    return make_world(spec, world)


def build_household(config: RunConfig, truth: HouseholdTruth, ontology: Ontology,
                    live: LiveState | None = None) -> Household:
    """The household (bt_robot.hri.household): each member made by its kind's factory, a
    simulated one with its own seed and rates ([[members]] or ``household`` and human_*)."""
    from bt_robot.hri.household import Household
    from bt_robot.hri.kinds import HUMANS, HumanSetup

    c = config
    people = []
    for i, m in enumerate(c.household_members()):
        mc = dataclasses.replace(c, human=m.get("kind", c.human),
                                 human_error_rate=float(m.get("error_rate", c.human_error_rate)),
                                 human_dont_know_rate=float(m.get("dont_know_rate", c.human_dont_know_rate)),
                                 seed=c.seed + 7919 * i)
        person = HUMANS[mc.human].make(HumanSetup(truth, ontology, mc, live))
        person.name = m["name"]
        people.append(person)
    return Household(people)


def build_context(config: RunConfig, ontology: Ontology, world: World, kb: KnowledgeBase,
                  learner: ContinualLearner, human: Household, *, live: LiveState | None = None,
                  log: Callable[[str], None] = print) -> RobotContext:
    """The tree's services (bt_robot.tree.context.RobotContext), with the belief model loaded from
    the KB (the prior, and a resumed run's answers) and a training worker."""
    from bt_robot.hri.kinds import HUMANS
    from bt_robot.tree import RobotContext, TrainingWorker, worth_prior
    from bt_robot.tree.believing import Beliefs

    beliefs = Beliefs(config.belief_config(), config.belief_model)
    beliefs.load(kb)
    return RobotContext(config=config, ontology=ontology, world=world, kb=kb, learner=learner, human=human,
                        trainer=TrainingWorker(), live=live, log=log, rng=random.Random(config.seed),
                        wall_clock_human=any(HUMANS[m.get("kind", "simulated")].wall_clock
                                             for m in config.household_members()),
                        beliefs=beliefs, worth_prior=worth_prior.load(config.worth_prior, config.worth_prior_weight))


def build_robot_tree(ctx: RobotContext, kb: KnowledgeBase, human_sources: Iterable[str]
                     ) -> tuple[py_trees.trees.BehaviourTree, py_trees.blackboard.Client]:
    """The behaviour tree for the KB's current session, counting the facts of ``human_sources``
    the session already holds toward its training condition."""
    from bt_robot.tree import build_tree

    n = kb.current_session
    new_facts = sum(kb.count_facts(session=n, source=s) for s in human_sources)
    return build_tree(ctx, session=n, sessions_done=n - 1, new_facts=new_facts)
