"""The ``[world]`` table of a run's config read into a :class:`~bt_robot.world.api.WorldConfig`."""

from __future__ import annotations

from typing import Any

from bt_robot.checks import build
from bt_robot.world.api import WorldConfig


def world_config(table: dict[str, Any], seed: int) -> WorldConfig:
    """A WorldConfig from the ``[world]`` table (nested ``noise``, ``battery``, ``clock`` tables are
    built as their dataclasses); ``seed`` unless the table sets one. An unknown key, a value of the
    wrong type or out of its field's range is a UserError naming the table, the key and the value."""
    return build(WorldConfig, {"seed": seed, **table}, "world")
