"""Checks of settings read from a file: types from dataclass annotations, ranges from field metadata,
names from registries. A leaf: it imports nothing of bt_robot but its errors.

Every part that reads settings (the run's ``[run]``, the world's ``[world]``, the belief model's
``[belief]``) declares them as a dataclass; :func:`check_types` checks a table's values against the
fields' annotations and the ranges declared with :func:`within`, :func:`refuse_unknown` refuses a
key that is no field, and a :class:`Registry` refuses a name that was never registered. Each
error names the key, the value and what would be right, with "did you mean" where a name is close.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import math
import types
import typing
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from bt_robot.errors import UserError, closest

T = TypeVar("T")


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` with the known name closest to ``name``, or "" when none is close."""
    hint = closest(str(name), list(known))
    return f"; did you mean {hint[0]!r}?" if hint else ""


def check_choice(value: Any, options: Iterable[str], key: str, where: str = "config") -> None:
    """A UserError unless ``value`` is one of ``options``: ``where: key = value is not one of ...``."""
    names = list(options)
    if value not in names:
        raise UserError(f"{where}: {key} = {value!r} is not one of {', '.join(names)}" + did_you_mean(value, names))


class Registry(dict[str, T], Generic[T]):
    """Named things of one kind (training conditions, relation rules, kinds of human): a dict that
    refuses a second registration of a name and checks the names a config gives."""

    def __init__(self, kind: str) -> None:
        super().__init__()
        self.kind = kind

    def add(self, name: str, item: T) -> T:
        """Registers ``item`` under ``name``; a ValueError when the name is taken."""
        if name in self:
            raise ValueError(f"{self.kind} {name!r} is registered twice")
        self[name] = item
        return item

    def copy(self) -> "Registry[T]":
        """A registry of the same kind with the same entries."""
        new: Registry[T] = Registry(self.kind)
        new.update(self)
        return new

    def check(self, name: Any, key: str, where: str = "config") -> None:
        """A UserError unless ``name`` is registered: names the key, the value, the registered names
        and the closest one."""
        check_choice(name, self, key, where)


# ---- ranges, declared once on a dataclass field ----------------------------------------------


@dataclass(frozen=True)
class Range:
    """The values a number may take: ``lo`` and ``hi`` (either may be None), each bound included
    unless ``lo_open`` / ``hi_open``."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

    def holds(self, value: float) -> bool:
        """Whether ``value`` lies in the range."""
        if self.lo is not None and (value <= self.lo if self.lo_open else value < self.lo):
            return False
        return not (self.hi is not None and (value >= self.hi if self.hi_open else value > self.hi))

    def __str__(self) -> str:
        def num(x: float) -> str:
            return repr(int(x)) if float(x).is_integer() else repr(x)

        low = None if self.lo is None else (f"above {num(self.lo)}" if self.lo_open else f"at least {num(self.lo)}")
        high = None if self.hi is None else (f"below {num(self.hi)}" if self.hi_open else f"at most {num(self.hi)}")
        if low and high and not self.lo_open and not self.hi_open:
            return f"between {num(typing.cast(float, self.lo))} and {num(typing.cast(float, self.hi))}"
        return " and ".join(b for b in (low, high) if b) or "any number"


def within(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           hi_open: bool = False) -> dict[str, Range]:
    """Field metadata declaring the range of a number (of each number, for a tuple), checked by
    :func:`check_types`: ``x: float = field(default=0.5, metadata=within(0, 1))``."""
    return {"range": Range(lo, hi, lo_open, hi_open)}


def field_range(f: dataclasses.Field) -> Range | None:
    """The range a field declares with :func:`within`, or None."""
    r = f.metadata.get("range")
    return r if isinstance(r, Range) else None


# ---- types, from the dataclasses' annotations ------------------------------------------------

_TYPE_NAMES = {bool: "true or false", int: "an integer", float: "a number", str: "a string (in quotes)",
               dict: "a table", _dt.datetime: "a date-time (e.g. 2026-03-02T07:00:00+00:00)"}


def what(value: Any) -> str:
    """What a TOML value is, in words ("a string", "an array")."""
    return {bool: "true/false", int: "an integer", float: "a number", str: "a string", list: "an array",
            dict: "a table"}.get(type(value), type(value).__name__)


def toml_value(v: Any) -> str:
    """``v`` written as a TOML value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if hasattr(v, "isoformat"):
        return v.isoformat()
    return '"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _expected(tp: Any) -> str:
    origin = typing.get_origin(tp)
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:  # tuple[X, ...]: any length
            return f"an array of {_expected(args[0])} values"
        return f"an array of {len(args)} {'numbers' if all(a is float for a in args) else 'values'}"
    if origin in (dict, list):
        return "a table" if origin is dict else "an array"
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_expected(a) for a in typing.get_args(tp) if a is not type(None))
    if dataclasses.is_dataclass(tp):
        return "a table"
    return _TYPE_NAMES.get(tp, getattr(tp, "__name__", str(tp)))


def _checked(value: Any, tp: Any, key: str, example: str) -> Any:
    """``value`` as type ``tp`` (an int where a float is expected becomes a float); raises
    UserError naming ``key`` and the expected type when it is not one."""
    def bad(extra: str = "") -> UserError:
        return UserError(f"{key} = {value!r} is {what(value)}{extra}; expected {_expected(tp)}" + example)

    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        for a in args:
            if a is type(None):
                continue
            try:
                return _checked(value, a, key, example)
            except UserError:
                pass
        raise bad()
    if tp is Any:
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise bad()
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad()
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad()
        if not math.isfinite(value):
            raise bad(" (not finite)")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise bad()
        return value
    if tp is _dt.datetime:
        if isinstance(value, _dt.datetime):
            return value
        if isinstance(value, str):
            try:
                _dt.datetime.fromisoformat(value)
                return value
            except ValueError:
                raise bad(" (not an ISO date-time)") from None
        raise bad()
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:  # tuple[X, ...]: any length
            if not isinstance(value, (list, tuple)):
                raise bad()
            return tuple(_checked(v, args[0], f"{key}[{i}]", example) for i, v in enumerate(value))
        if not isinstance(value, (list, tuple)) or len(value) != len(args):
            raise bad()
        return tuple(_checked(v, a, f"{key}[{i}]", example) for i, (v, a) in enumerate(zip(value, args)))
    if origin is dict or tp is dict:
        if not isinstance(value, dict):
            raise bad()
        return value
    if origin is list or tp is list:
        if not isinstance(value, list):
            raise bad()
        return value
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise bad()
        return check_types(typing.cast(type, tp), value, key)
    return value


def _in_range(value: Any, r: Range, key: str) -> None:
    for v in value if isinstance(value, tuple) else (value,):
        if isinstance(v, (int, float)) and not isinstance(v, bool) and not r.holds(v):
            raise UserError(f"{key} must be {r}, got {value!r}")


def refuse_unknown(table: dict[str, Any], cls: type, section: str, also: tuple[str, ...] = ()) -> None:
    """A UserError naming the first key of ``table`` that is not a field of dataclass ``cls`` (nor
    one of ``also``), with the closest known name and the known ones; the tables of nested
    dataclass fields are checked too (``[section.field]``)."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    names = [*also, *fields]
    hints = typing.get_type_hints(cls)
    for key, value in table.items():
        if key not in names:
            raise UserError(f"config [{section}]: unknown setting {key!r}" + did_you_mean(key, names)
                            + f" (known: {', '.join(names)})")
        tp = hints.get(key)
        if isinstance(value, dict) and dataclasses.is_dataclass(tp):
            refuse_unknown(value, typing.cast(type, tp), f"{section}.{key}")


def check_types(cls: type, table: dict[str, Any], section: str) -> dict[str, Any]:
    """Every value of ``table`` whose key is a field of dataclass ``cls``, checked against that
    field's annotation (nested dataclasses are checked as tables) and the range it declares
    (:func:`within`); returns the values as the fields take them. Keys that are not fields are left
    to the caller (its "unknown setting", :func:`refuse_unknown`)."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    out = dict(table)
    for name, value in table.items():
        if name not in hints or name not in fields:
            continue
        default = fields[name].default
        example = ""
        if default is not dataclasses.MISSING and not isinstance(default, (dict, type(None))):
            example = f", e.g. {name} = {toml_value(default)}"
        key = f"{section}.{name}"
        out[name] = _checked(value, hints[name], key, example)
        r = field_range(fields[name])
        if r is not None:
            _in_range(out[name], r, key)
    return out


def build(cls: type[T], table: dict[str, Any], section: str) -> T:
    """An instance of dataclass ``cls`` from ``table``: unknown keys refused, every value checked
    (:func:`check_types`), nested tables built as their dataclasses, ISO date-times parsed."""
    refuse_unknown(table, cls, section)
    values = check_types(cls, table, section)
    hints = typing.get_type_hints(cls)
    for name, value in values.items():
        tp = hints[name]
        if isinstance(value, dict) and dataclasses.is_dataclass(tp):
            values[name] = build(typing.cast(type, tp), value, f"{section}.{name}")
        elif tp is _dt.datetime and isinstance(value, str):
            values[name] = _dt.datetime.fromisoformat(value)
    return cls(**values)


def check_ranges(obj: Any, section: str) -> None:
    """A UserError naming the first field of dataclass instance ``obj`` (or of a dataclass it
    holds) whose value lies outside the range it declares (:func:`within`):
    ``section.field must be ..., got value``."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        r = field_range(f)
        if r is not None:
            _in_range(value, r, f"{section}.{f.name}")
        elif dataclasses.is_dataclass(value) and not isinstance(value, type):
            check_ranges(value, f"{section}.{f.name}")
