"""The answer branch: a person's pending question is answered before anything else."""

from __future__ import annotations

import queue

from py_trees.common import Status
from typing_extensions import override

from bt_robot.tree import context as K
from bt_robot.tree.behaviour import RobotBehaviour
from bt_robot.tree.context import RobotContext


class UserQuestionPending(RobotBehaviour):
    """SUCCESS (and the question on the blackboard) when a person asked something."""

    def __init__(self, ctx: RobotContext, name: str = "UserQuestion?"):
        super().__init__(name, ctx, writes=(K.USER_QUESTION,))

    @override
    def update(self) -> Status:
        questions = self.ctx.user_questions
        if questions.empty():  # most ticks: nobody asked (no exception raised and caught for it)
            return Status.FAILURE
        try:
            item = questions.get_nowait()
        except queue.Empty:
            return Status.FAILURE
        self.bb.set(K.USER_QUESTION, item if isinstance(item, tuple) else (item, None))
        return Status.SUCCESS

    def fails_unchanged(self) -> bool:
        """Whether :meth:`update` would now return FAILURE and change nothing: nobody asked
        (bt_robot.tree.resting; asking changes nothing)."""
        return self.ctx.user_questions.empty()


class AnswerUserQuestion(RobotBehaviour):
    """Answers from experience (SPARQL) or general knowledge (the embedding) via the reasoner;
    a message that corrects the fact the robot just said back ("no, I meant the bathroom")
    retracts it and stores the right one instead."""

    def __init__(self, ctx: RobotContext, name: str = "AnswerUserQuestion"):
        super().__init__(name, ctx, reads=(K.USER_QUESTION,), writes=(K.LAST_ANSWER, K.ACTIVITY))

    @override
    def update(self) -> Status:
        text, reply = self.bb.get(K.USER_QUESTION)
        self.bb.set(K.ACTIVITY, "answering")
        from bt_robot.tree.phases import apply_correction

        reasoner = self.ctx.reasoner
        corrected = apply_correction(self.ctx, text)  # "no, I meant ..." about the fact just said back
        if corrected is not None:
            answer = corrected
        elif reasoner is None:
            answer = "I cannot answer questions in this run."
        else:
            answer = reasoner(text)
        self.bb.set(K.LAST_ANSWER, answer)
        if reply is not None:
            reply(answer)
        elif self.ctx.live is not None:
            self.ctx.live.say("human", text)
            self.ctx.live.say("robot", answer)
        self.ctx.log(f"  question: {text}\n  answer: {answer}")
        return Status.SUCCESS
