"""One typed configuration for a run, loaded from a TOML file and overridden by flags.

Sections mirror the parts of the system: ``[run]`` (this module's :class:`RunConfig` fields),
``[world]`` (fields of :class:`bt_robot.world.api.WorldConfig`; nested ``[world.noise]``,
``[world.battery]``, ``[world.clock]``), ``[kge]`` (fields of the embedding's config). The
``[world]`` and ``[kge]`` tables are kept as plain dicts here and turned into their dataclasses
where those parts are built, so reading a config imports neither sapien nor torch.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import math
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bt_robot.errors import UserError, closest

PRIORS = ("thor_u", "none")
TAIL_RULES = ("experience_first", "embedding")
BELIEFS = ("dawid_skene", "trust")
MEMBER_KEYS = ("name", "kind", "error_rate", "dont_know_rate")


def __getattr__(name: str) -> Any:
    if name == "RELATION_RULES":  # the registry's names (bt_robot.tree.rules), read when asked for
        from bt_robot.tree.rules import RELATION_RULES

        return tuple(RELATION_RULES)
    if name == "CONDITIONS":  # the training conditions (bt_robot.tree.conditions)
        from bt_robot.tree.conditions import TRAINING_CONDITIONS

        return tuple(TRAINING_CONDITIONS)
    if name == "HUMANS":  # the kinds of human (bt_robot.hri.kinds)
        from bt_robot.hri.kinds import HUMANS

        return tuple(HUMANS)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass
class RunConfig:
    """How the robot's long run goes. Every field can be set in ``[run]`` of a TOML file."""

    scene: str = "default"  # a scene file, or a name in scenes/ ("default", "small")
    sessions: int = 6  # learning sessions to complete
    prior: str = "thor_u"  # "thor_u": the household graph's train split as prior knowledge; "none"
    # "thor_u": the share of the train split the robot knows (a stable, seed-independent subset).
    # Half: the rest is the household's to teach (with all of it, nothing general is left to
    # learn and a learning curve is flat by construction; docs/robot.md)
    prior_share: float = 0.5
    # the home exam: this share of the home's facts the prior lacks is held out (never told by
    # the simulated person, never trained on); see bt_robot.exam
    exam_share: float = 0.42
    condition: str = "facts"  # when to train: "facts" | "battery" | "night"
    facts_per_session: int = 15  # "facts": train after this many new human-given facts
    battery_threshold: float = 0.35  # "battery": dock and train below this level
    resume_battery: float = 0.8  # leave the dock again above this level
    critical_battery: float = 0.15  # any condition: go and recharge below this level
    relation_rule: str = "least_known"  # which relation to ask about: a name in bt_robot.tree.rules.RELATION_RULES
    # which tail to guess: "experience_first" (what the sighting shows, for the spatial relations,
    # else the embedding's best open tail) | "embedding" (always the embedding's, as in the method's paper)
    tail_rule: str = "experience_first"
    human: str = "simulated"  # who answers: a name in bt_robot.hri.kinds.HUMANS (simulated, terminal, web, ...)
    human_error_rate: float = 0.0  # simulated human: share of wrong answers
    human_dont_know_rate: float = 0.05  # simulated human: share of "I don't know"
    human_delay: tuple[float, float] = (1.0, 4.0)  # simulated human: answer delay, simulated seconds
    human_silence_rate: float = 0.0  # simulated human: share of questions never answered
    # simulated human: judges every guess by what she knows (the household graph and the scene),
    # so a guess about what neither says anything on gets "no"; false: "I don't know" instead
    human_closed_world: bool = True
    answer_timeout: float = 30.0  # seconds to wait for an answer before moving on
    tick_seconds: float = 0.5  # simulated seconds per tick
    training_sim_seconds: float = 1800.0  # simulated time a training session takes (the clock waits for it)
    session_validation: str = "prior"  # early stopping of robot sessions: "prior" (THOR_U valid, measured best) | "none" (fixed epochs)
    session_epochs: int = 40  # epochs of a robot session (the most, with "prior" validation)
    min_confidence: float = 0.5  # detections below this are ignored
    max_ticks: int = 400_000  # safety stop
    seed: int = 0
    # how many simulated people live in the home (each with the human_* rates), unless
    # [[members]] tables name them one by one (name, kind, error_rate, dont_know_rate)
    household: int = 1
    world: dict[str, Any] = field(default_factory=dict)
    kge: dict[str, Any] = field(default_factory=dict)
    # [belief]: model = "dawid_skene" (believe by evidence, bt_robot.belief) | "trust" (every
    # answer is a fact), and any field of bt_robot.belief.BeliefConfig
    belief: dict[str, Any] = field(default_factory=dict)
    members: list[dict[str, Any]] = field(default_factory=list)

    @property
    def belief_model(self) -> str:
        """The [belief] table's model: dawid_skene (the default) or trust."""
        return str(self.belief.get("model", "dawid_skene"))

    def belief_config(self):
        """The [belief] table as a :class:`bt_robot.belief.BeliefConfig` (checked)."""
        from bt_robot.belief import BeliefConfig

        table = {k: v for k, v in self.belief.items() if k != "model"}
        refuse_unknown(table, BeliefConfig, "belief", also=("model",))
        table = check_types(BeliefConfig, table, "belief")
        if "group_prior" in table:
            table["group_prior"] = {**BeliefConfig().group_prior,
                                    **{g: tuple(float(x) for x in v) for g, v in table["group_prior"].items()}}
        cfg = BeliefConfig(**table)
        cfg.check()
        return cfg

    def household_members(self) -> list[dict[str, Any]]:
        """The household's members: [[members]] as given, or ``household`` simulated people
        ("simulated" alone; "person_1".. when several) with the run's human_* rates."""
        if self.members:
            return [dict(m) for m in self.members]
        if self.household == 1:
            return [{"name": self.human if self.human != "simulated" else "simulated", "kind": self.human}]
        return [{"name": f"person_{i + 1}", "kind": self.human} for i in range(self.household)]

    def validate(self, where: str = "config") -> "RunConfig":
        """Checks every choice and range, naming ``where`` and the key; returns self."""
        def choice(name: str, options: tuple[str, ...]) -> None:
            value = getattr(self, name)
            if value not in options:
                hint = closest(str(value), options)
                raise UserError(
                    f"{where}: run.{name} = {value!r} is not one of {', '.join(options)}"
                    + (f"; did you mean {hint[0]!r}?" if hint else "")
                )

        from bt_robot.tree.conditions import TRAINING_CONDITIONS

        choice("condition", tuple(TRAINING_CONDITIONS))
        from bt_robot.hri.kinds import HUMANS

        choice("human", tuple(HUMANS))
        from bt_robot.tree.rules import RELATION_RULES

        choice("relation_rule", tuple(RELATION_RULES))
        choice("tail_rule", TAIL_RULES)
        choice("prior", PRIORS)
        choice("session_validation", ("none", "prior"))
        if self.belief_model not in BELIEFS:
            hint = closest(self.belief_model, BELIEFS)
            raise UserError(f"{where}: belief.model = {self.belief_model!r} is not one of {', '.join(BELIEFS)}"
                            + (f"; did you mean {hint[0]!r}?" if hint else ""))
        try:
            self.belief_config()
        except UserError as exc:
            raise UserError(f"{where}: {exc}") from None
        if int(self.household) < 1:
            raise UserError(f"{where}: run.household must be at least 1 person, got {self.household!r}")
        seen_names: set[str] = set()
        for i, m in enumerate(self.members):
            if not isinstance(m, dict):
                raise UserError(f"{where}: members[{i}] = {m!r} is not a table; expected [[members]] with name = \"...\"")
            for k in m:
                if k not in MEMBER_KEYS:
                    hint = closest(k, MEMBER_KEYS)
                    raise UserError(f"{where}: members[{i}]: unknown setting {k!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                                    + f" (known: {', '.join(MEMBER_KEYS)})")
            name = m.get("name")
            if not isinstance(name, str) or not name.strip():
                raise UserError(f"{where}: members[{i}] needs a name = \"...\"")
            if name in seen_names:
                raise UserError(f"{where}: members[{i}]: the name {name!r} is given twice")
            seen_names.add(name)
            kind = m.get("kind", "simulated")
            if kind not in HUMANS:
                raise UserError(f"{where}: members[{i}] ({name}): kind {kind!r} is not one of {', '.join(HUMANS)}")
            for k in ("error_rate", "dont_know_rate"):
                if k in m and (isinstance(m[k], bool) or not isinstance(m[k], (int, float)) or not 0 <= m[k] <= 1):
                    raise UserError(f"{where}: members[{i}] ({name}): {k} = {m[k]!r} must be a number between 0 and 1")
        for name in ("sessions", "facts_per_session", "max_ticks", "session_epochs"):
            if int(getattr(self, name)) < 1:
                raise UserError(f"{where}: run.{name} must be at least 1, got {getattr(self, name)!r}")
        if not 0.0 < float(self.prior_share) <= 1.0:
            raise UserError(f"{where}: run.prior_share must be above 0 and at most 1, got {self.prior_share!r}")
        for name in ("battery_threshold", "resume_battery", "critical_battery", "exam_share", "human_error_rate", "human_dont_know_rate", "min_confidence"):
            v = float(getattr(self, name))
            if not 0.0 <= v <= 1.0:
                raise UserError(f"{where}: run.{name} must be between 0 and 1, got {v!r}")
        if not isinstance(self.human_closed_world, bool):
            raise UserError(f"{where}: run.human_closed_world must be true or false, got {self.human_closed_world!r}")
        if self.tick_seconds <= 0 or self.answer_timeout <= 0:
            raise UserError(f"{where}: run.tick_seconds and run.answer_timeout must be positive")
        self.human_delay = tuple(float(x) for x in self.human_delay)  # type: ignore[assignment]
        return self

    def to_dict(self) -> dict[str, Any]:
        """The config as plain values (what to_toml writes)."""
        d = dataclasses.asdict(self)
        d["human_delay"] = list(self.human_delay)
        return d

    def to_toml(self) -> str:
        """The config as TOML (what a run directory records as ``config.toml``)."""
        d = self.to_dict()
        world, kge, belief, members = d.pop("world"), d.pop("kge"), d.pop("belief"), d.pop("members")
        lines = ["[run]"] + [f"{k} = {_toml_value(v)}" for k, v in d.items()]
        for name, table in (("world", world), ("kge", kge), ("belief", belief)):
            lines += _toml_table(name, table)
        for m in members:
            lines += ["", "[[members]]"] + [f"{k} = {_toml_value(v)}" for k, v in m.items()]
        return "\n".join(lines) + "\n"


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if hasattr(v, "isoformat"):
        return v.isoformat()
    return '"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _toml_table(name: str, table: dict[str, Any]) -> list[str]:
    flat = {k: v for k, v in table.items() if not isinstance(v, dict)}
    nested = {k: v for k, v in table.items() if isinstance(v, dict)}
    lines = ["", f"[{name}]"] + [f"{k} = {_toml_value(v)}" for k, v in flat.items()]
    for k, v in nested.items():
        lines += _toml_table(f"{name}.{k}", v)
    return lines


# ---- the types of a config's values, from the dataclasses' annotations ------------------------

_TYPE_NAMES = {bool: "true or false", int: "an integer", float: "a number", str: "a string (in quotes)",
               dict: "a table", _dt.datetime: "a date-time (e.g. 2026-03-02T07:00:00+00:00)"}


def _what(value: Any) -> str:
    return {bool: "true/false", int: "an integer", float: "a number", str: "a string", list: "an array",
            dict: "a table"}.get(type(value), type(value).__name__)


def _expected(tp: Any) -> str:
    origin = typing.get_origin(tp)
    if origin is tuple:
        args = typing.get_args(tp)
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
        return UserError(f"{key} = {value!r} is {_what(value)}{extra}; expected {_expected(tp)}" + example)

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


def refuse_unknown(table: dict[str, Any], cls: type, section: str, also: tuple[str, ...] = ()) -> None:
    """A UserError naming the first key of ``table`` that is not a field of dataclass ``cls`` (nor
    one of ``also``), with the closest known name and the known ones."""
    names = [*also, *(f.name for f in dataclasses.fields(cls))]
    for key in table:
        if key not in names:
            hint = closest(key, names)
            raise UserError(f"config [{section}]: unknown setting {key!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                            + f" (known: {', '.join(names)})")


def check_types(cls: type, table: dict[str, Any], section: str) -> dict[str, Any]:
    """Every value of ``table`` whose key is a field of dataclass ``cls``, checked against that
    field's annotation (nested dataclasses are checked as tables); returns the values as the
    fields take them. Keys that are not fields are left to the caller (its "unknown setting")."""
    hints = typing.get_type_hints(cls)
    defaults = {f.name: f.default for f in dataclasses.fields(cls)
                if f.default is not dataclasses.MISSING}
    out = dict(table)
    for name, value in table.items():
        if name not in hints:
            continue
        example = ""
        if name in defaults and not isinstance(defaults[name], (dict, type(None))):
            example = f", e.g. {name} = {_toml_value(defaults[name])}"
        out[name] = _checked(value, hints[name], f"{section}.{name}", example)
    return out


def _read_toml(path: Path) -> dict[str, Any]:
    from bt_robot.capped import CONFIG_BYTES, parse, read_bytes

    try:
        text = read_bytes(path, CONFIG_BYTES, "config file").decode("utf-8")  # capped: /dev/zero is refused
    except FileNotFoundError:
        raise UserError(f"{path}: config file not found") from None
    except IsADirectoryError:
        raise UserError(f"{path}: is a directory; give a TOML file with [run], [world], [kge] tables") from None
    except UnicodeDecodeError as exc:
        line = exc.object[: exc.start].count(b"\n") + 1
        raise UserError(f"{path}:{line}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x}); a config is a UTF-8 "
                        "TOML file") from None
    except OSError as exc:
        raise UserError(f"{path}: cannot be read ({exc.strerror})") from None
    try:
        return parse(lambda: tomllib.loads(text), path, "config file")
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{path}: malformed TOML: {exc}") from None


def load_config(path: Path | str | None = None, overrides: dict[str, Any] | None = None) -> RunConfig:
    """Defaults, then the TOML file's ``[run]``/``[world]``/``[kge]``, then ``overrides``.

    Every value's type is checked against its field's annotation (:func:`check_types`), in
    ``[run]`` and in the ``[world]`` / ``[kge]`` tables, naming the file, the key and the type."""
    data: dict[str, Any] = {}
    where = "defaults"
    if path is not None:
        path = Path(path)
        where = str(path)
        raw = _read_toml(path)
        unknown_tables = set(raw) - {"run", "world", "kge", "belief", "members"}
        if unknown_tables:
            raise UserError(f"{path}: unknown table(s) {sorted(unknown_tables)}; expected [run], [world], [kge], "
                            "[belief], [[members]]")
        if "members" in raw and not isinstance(raw["members"], list):
            raise UserError(f"{path}: members must be an array of tables ([[members]] with name = \"...\")")
        for name in ("run", "world", "kge", "belief"):
            if name in raw and not isinstance(raw[name], dict):
                raise UserError(f"{path}: {name} = {raw[name]!r} is {_what(raw[name])}; expected a table [{name}]")
        data.update(raw.get("run", {}))
        data["world"] = raw.get("world", {})
        data["kge"] = raw.get("kge", {})
        data["belief"] = raw.get("belief", {})
        data["members"] = raw.get("members", [])
    for k, v in (overrides or {}).items():
        if v is not None:
            data[k] = v
    names = {f.name for f in dataclasses.fields(RunConfig)}
    for k in data:
        if k not in names:
            hint = closest(k, names)
            raise UserError(f"{where}: unknown setting run.{k}" + (f"; did you mean {hint[0]!r}?" if hint else ""))
    try:
        data = check_types(RunConfig, data, "run")
        from bt_robot.kge.config import KGEConfig  # neither imports torch nor sapien
        from bt_robot.world.api import WorldConfig

        check_types(WorldConfig, data.get("world", {}), "world")
        check_types(KGEConfig, data.get("kge", {}), "kge")
    except UserError as exc:
        raise UserError(f"{where}: {exc}") from None
    return RunConfig(**data).validate(where)
