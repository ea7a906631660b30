"""One typed configuration for a run, loaded from a TOML file and overridden by flags.

Sections mirror the parts of the system: ``[run]`` (this module's :class:`RunConfig` fields),
``[world]`` (fields of :class:`bt_robot.world.api.WorldConfig`; nested ``[world.noise]``,
``[world.battery]``, ``[world.clock]``), ``[kge]`` (fields of the embedding's config). The
``[world]`` and ``[kge]`` tables are kept as plain dicts here and turned into their dataclasses
where those parts are built, so reading a config imports neither sapien nor torch.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bt_robot.errors import UserError, closest

CONDITIONS = ("facts", "battery", "night")
PRIORS = ("thor_u", "none")
TAIL_RULES = ("experience_first", "embedding")


def __getattr__(name: str) -> Any:
    if name == "RELATION_RULES":  # the registry's names (bt_robot.tree.rules), read when asked for
        from bt_robot.tree.rules import RELATION_RULES

        return tuple(RELATION_RULES)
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
    world: dict[str, Any] = field(default_factory=dict)
    kge: dict[str, Any] = field(default_factory=dict)

    def validate(self, where: str = "config") -> "RunConfig":
        def choice(name: str, options: tuple[str, ...]) -> None:
            value = getattr(self, name)
            if value not in options:
                hint = closest(str(value), options)
                raise UserError(
                    f"{where}: run.{name} = {value!r} is not one of {', '.join(options)}"
                    + (f"; did you mean {hint[0]!r}?" if hint else "")
                )

        choice("condition", CONDITIONS)
        from bt_robot.hri.kinds import HUMANS

        choice("human", tuple(HUMANS))
        from bt_robot.tree.rules import RELATION_RULES

        choice("relation_rule", tuple(RELATION_RULES))
        choice("tail_rule", TAIL_RULES)
        choice("prior", PRIORS)
        choice("session_validation", ("none", "prior"))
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
        d = dataclasses.asdict(self)
        d["human_delay"] = list(self.human_delay)
        return d

    def to_toml(self) -> str:
        """The config as TOML (what a run directory records as ``config.toml``)."""
        d = self.to_dict()
        world, kge = d.pop("world"), d.pop("kge")
        lines = ["[run]"] + [f"{k} = {_toml_value(v)}" for k, v in d.items()]
        for name, table in (("world", world), ("kge", kge)):
            lines += _toml_table(name, table)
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


def load_config(path: Path | str | None = None, overrides: dict[str, Any] | None = None) -> RunConfig:
    """Defaults, then the TOML file's ``[run]``/``[world]``/``[kge]``, then ``overrides``."""
    data: dict[str, Any] = {}
    where = "defaults"
    if path is not None:
        path = Path(path)
        where = str(path)
        try:
            raw = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise UserError(f"{path}: config file not found") from None
        except tomllib.TOMLDecodeError as exc:
            raise UserError(f"{path}: malformed TOML: {exc}") from None
        unknown_tables = set(raw) - {"run", "world", "kge"}
        if unknown_tables:
            raise UserError(f"{path}: unknown table(s) {sorted(unknown_tables)}; expected [run], [world], [kge]")
        data.update(raw.get("run", {}))
        data["world"] = raw.get("world", {})
        data["kge"] = raw.get("kge", {})
    for k, v in (overrides or {}).items():
        if v is not None:
            data[k] = v
    names = {f.name for f in dataclasses.fields(RunConfig)}
    for k in data:
        if k not in names:
            hint = closest(k, names)
            raise UserError(f"{where}: unknown setting run.{k}" + (f"; did you mean {hint[0]!r}?" if hint else ""))
    return RunConfig(**data).validate(where)
