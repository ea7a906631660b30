"""The one function that builds the robot's behaviour tree."""

from __future__ import annotations

import py_trees
from py_trees.common import Access

from bt_robot.tree import board, composites
from bt_robot.tree import context as K
from bt_robot.tree.answering import AnswerUserQuestion, UserQuestionPending
from bt_robot.tree.conditions import TRAINING_CONDITIONS
from bt_robot.tree.context import RobotContext
from bt_robot.tree.exploration import BatteryLow, ChargeUntil, GoToDock, GoToNextPlace, LookAround
from bt_robot.tree.interaction import NextDetection, QueryKB, dialogue_subtree
from bt_robot.tree.training import TrainingCondition, TrainSession


def build_root(ctx: RobotContext) -> py_trees.behaviour.Behaviour:
    """::

        Life (selector)
        |-- AnswerUser (sequence): UserQuestion? -> AnswerUserQuestion
        |-- Learn (sequence): TrainingCondition? -> [GoToDock] -> TrainSession -> [ChargeUntil | SleepUntilMorning]
        |-- Recharge (sequence): BatteryLow? -> GoToDock -> ChargeUntil
        `-- Explore (selector)
            |-- Interact (sequence): NextDetection -> QueryKB (A) -> Dialogue (B, C: see
            |   bt_robot.tree.interaction.dialogue_subtree): AskHuman -> UpdateKB
            `-- GoLook (sequence): GoToNextPlace -> LookAround

    Learning and exploring are branches of one selector, so they never run together; the
    answer branch has the highest priority. ``[...]`` parts depend on the training condition
    (its ``before`` and ``after`` steps, :mod:`bt_robot.tree.conditions`).
    """
    cond = TRAINING_CONDITIONS[ctx.config.condition]  # its steps around the training (bt_robot.tree.conditions)
    learn_children: list[py_trees.behaviour.Behaviour] = [
        TrainingCondition(ctx), *cond.before(ctx), TrainSession(ctx), *cond.after(ctx),
    ]
    return composites.Selector("Life", memory=False, children=[
        composites.Sequence("AnswerUser", memory=True, children=[
            UserQuestionPending(ctx), AnswerUserQuestion(ctx),
        ]),
        composites.Sequence("Learn", memory=True, children=learn_children),
        composites.Sequence("Recharge", memory=True, children=[
            BatteryLow(ctx, ctx.config.critical_battery, ctx.config.resume_battery),
            GoToDock(ctx, name="GoToDock (recharge)"), ChargeUntil(ctx, ctx.config.resume_battery, name="ChargeUntil (recharge)"),
        ]),
        composites.Selector("Explore", memory=False, children=[
            composites.Sequence("Interact", memory=True, children=[
                NextDetection(ctx), QueryKB(ctx), dialogue_subtree(ctx),
            ]),
            composites.Sequence("GoLook", memory=True, children=[
                GoToNextPlace(ctx), LookAround(ctx),
            ]),
        ]),
    ])


def init_blackboard(ctx: RobotContext, session: int, sessions_done: int, new_facts: int) -> py_trees.blackboard.Client:
    """Registers every key in the tree's namespace and sets the starting values."""
    bb = board.Client(name="Robot", namespace=ctx.namespace)
    for key in K.KEYS:
        bb.register_key(key=key, access=Access.WRITE)
    bb.set(K.DETECTIONS, [])
    bb.set(K.DETECTION, None)
    bb.set(K.GUESS, None)
    bb.set(K.QUESTION, None)
    bb.set(K.OUTCOME, None)
    bb.set(K.NEW_FACTS, new_facts)
    bb.set(K.SESSION, session)
    bb.set(K.SESSIONS_DONE, sessions_done)
    bb.set(K.PLACE, None)
    bb.set(K.ACTIVITY, "idle")
    bb.set(K.USER_QUESTION, None)
    bb.set(K.LAST_ANSWER, None)
    bb.set(K.TRAINED_THIS_NIGHT, False)
    bb.set(K.CONVERSATION, None)
    return bb


def build_tree(ctx: RobotContext, session: int = 1, sessions_done: int = 0, new_facts: int = 0):
    """The robot's tree and its blackboard client: ``(py_trees.trees.BehaviourTree, client)``."""
    bb = init_blackboard(ctx, session, sessions_done, new_facts)
    tree = py_trees.trees.BehaviourTree(build_root(ctx))
    return tree, bb
