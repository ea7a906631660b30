"""The robot's behaviour tree (py_trees): behaviours, conditions, and :func:`build_tree`."""

from bt_robot.tree.build import build_root, build_tree
from bt_robot.tree.context import Guess, RobotContext
from bt_robot.tree.training import TrainingWorker

__all__ = ["Guess", "RobotContext", "TrainingWorker", "build_root", "build_tree"]
