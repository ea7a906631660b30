"""The ``[world]`` table of a run's config read into a :class:`~bt_robot.world.api.WorldConfig`."""

from __future__ import annotations

import dataclasses
import datetime as dt
from typing import Any

from bt_robot.config import refuse_unknown
from bt_robot.errors import UserError
from bt_robot.world.api import BatteryConfig, ClockConfig, NoiseConfig, WorldConfig

NESTED: dict[str, type] = {"noise": NoiseConfig, "battery": BatteryConfig, "clock": ClockConfig}


def world_config(table: dict[str, Any], seed: int) -> WorldConfig:
    """A WorldConfig from the ``[world]`` table (nested ``noise``, ``battery``, ``clock`` tables);
    ``seed`` unless the table sets one. A wrong key or value is a UserError naming the table."""
    kwargs: dict[str, Any] = {}
    for key, value in dict(table).items():
        if key in NESTED:
            sub = dict(value)
            if key == "clock" and isinstance(sub.get("start"), str):
                sub["start"] = dt.datetime.fromisoformat(sub["start"])
            try:
                kwargs[key] = NESTED[key](**sub)
            except TypeError as exc:
                raise UserError(f"config [world.{key}]: {exc}") from None
        else:
            kwargs[key] = value
    kwargs.setdefault("seed", seed)
    refuse_unknown(kwargs, WorldConfig, "world")
    names = [f.name for f in dataclasses.fields(WorldConfig)]
    try:
        return WorldConfig(**kwargs)
    except TypeError as exc:
        raise UserError(f"config [world]: {exc}; known settings: {', '.join(names)}") from None
