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
from enum import StrEnum
from pathlib import Path
from typing import Any

from bt_robot.checks import (
    Registry,
    check_choice,
    check_ranges,
    check_types,
    did_you_mean,
    refuse_unknown,
    toml_value,
    what,
    within,
)
from bt_robot.errors import UserError


@dataclass(frozen=True)
class PriorKnowledge:
    """What the robot knows before it meets its household: a registered kind of prior.

    ``general``: a share (``prior_share``) of the household graph's (THOR_U's) training split is
    known, in the KB's prior graph, trained on in session 0 (the learner's first session) and
    validated on the split's validation triples; without it the robot starts from an untrained
    embedding, session 0 only measures it, and the robot's sessions train without validation."""

    name: str
    general: bool

    @property
    def sessions_before_the_robot(self) -> int:
        """Sessions the learner trained before the robot's first (1: session 0 on the prior)."""
        return 1 if self.general else 0


PRIOR_KNOWLEDGE: Registry[PriorKnowledge] = Registry("prior knowledge")
PRIOR_KNOWLEDGE.add("thor_u", PriorKnowledge("thor_u", general=True))
PRIOR_KNOWLEDGE.add("none", PriorKnowledge("none", general=False))
PRIORS = tuple(PRIOR_KNOWLEDGE)


@dataclass(frozen=True)
class SessionValidation:
    """How a robot session stops early: a registered kind. ``on_prior``: validated on the
    household graph's validation split (the best epoch measured); else a fixed number of epochs."""

    name: str
    on_prior: bool


SESSION_VALIDATIONS: Registry[SessionValidation] = Registry("session validation")
SESSION_VALIDATIONS.add("prior", SessionValidation("prior", on_prior=True))
SESSION_VALIDATIONS.add("none", SessionValidation("none", on_prior=False))
class TailRule(StrEnum):
    """``[run] tail_rule``: guess a spatial relation's tail from the sighting first, or always ask the embedding."""

    EXPERIENCE_FIRST = "experience_first"
    EMBEDDING = "embedding"


class NewClassInit(StrEnum):
    """``[run] new_class_init``: where a class new to the embedding starts (bt_robot.tree.resemble)."""

    RANDOM = "random"
    RESEMBLANCE = "resemblance"


TAIL_RULES = tuple(TailRule)
NEW_CLASS_INITS = tuple(NewClassInit)
BELIEFS = ("dawid_skene", "trust")
MEMBER_KEYS = ("name", "kind", "error_rate", "dont_know_rate")


@dataclass
class RunConfig:
    """How the robot's long run goes. Every field can be set in ``[run]`` of a TOML file."""

    scene: str = "default"  # a scene file, or a name in scenes/ ("default", "small")
    sessions: int = field(default=6, metadata=within(1))  # learning sessions to complete
    prior: str = "thor_u"  # "thor_u": the household graph's train split as prior knowledge; "none"
    # "thor_u": the share of the train split the robot knows (a stable, seed-independent subset).
    # Half: the rest is the household's to teach (with all of it, nothing general is left to
    # learn and a learning curve is flat by construction; docs/robot.md)
    prior_share: float = field(default=0.5, metadata=within(0, 1, lo_open=True))
    # the home exam: this share of the home's facts the prior lacks is held out (never told by
    # the simulated person, never trained on); see bt_robot.exam
    exam_share: float = field(default=0.42, metadata=within(0, 1))
    condition: str = "facts"  # when to train: "facts" | "battery" | "night"
    facts_per_session: int = field(default=15, metadata=within(1))  # "facts": train after this many new human-given facts
    battery_threshold: float = field(default=0.35, metadata=within(0, 1))  # "battery": dock and train below this level
    resume_battery: float = field(default=0.8, metadata=within(0, 1))  # leave the dock again above this level
    critical_battery: float = field(default=0.15, metadata=within(0, 1))  # any condition: go and recharge below this level
    relation_rule: str = "gain"  # which relation to ask about: a name in bt_robot.tree.rules.RELATION_RULES
    # the "gain" rule: the fewest new facts a question must be expected to bring to be asked (the
    # run's own tally; it falls to nothing over a round of exploration that asks nothing;
    # bt_robot.tree.worth). Also the least the open question after a no, and "Anything else?", must bring
    ask_worth: float = field(default=0.4, metadata=within(0, 1))
    # the "gain" rule: may ask the open question at once ("Where is the mug?") where that should
    # bring more than the guess first (its named tail is the belief model's group "open_first")
    ask_open_first: bool = True
    # the "gain" rule: each relation's tally of what its open questions and its "Anything else?"
    # bought read shrunk towards all relations' (bt_robot.tree.worth.pooled_share); false: towards
    # a half. Tuning seeds 1-8: 0.483 new facts a question against 0.448 (docs/robot.md)
    worth_pooled: bool = True
    # the "gain" rule: its tallies start from what the same questions bought in other homes
    # (bt_robot.tree.worth_prior): "homes" (data/worth_prior/homes.json, from seeds no report
    # uses) | "none" (they start empty) | a path to a table `bt-robot experiment worth-prior` wrote
    worth_prior: str = "homes"
    # ... each of its shares read as this many questions asked before the run's own (0: none).
    # Tuning seeds 1-8: 0.525 new facts a question against 0.483 without it (docs/robot.md)
    worth_prior_weight: float = field(default=25.0, metadata=within(0, 10_000))
    # an open question names at most this many of the tails the robot knows ("Besides a cabinet,
    # a dresser, a fridge and 20 more, what else can a towel be used on?"; 0: every one): this
    # home's first (what its people said), then the embedding's likeliest. The person leaves out
    # only the tails said (bt_robot.tree.phases.said_known). Tuning seeds 1-8, against naming every
    # one: 4 lost 0.067 new facts a question; 6 0.018 ± 0.025 and 10 0.008 ± 0.034, while the
    # final home exam rose 0.013 ± 0.012 and 0.011 ± 0.010 (docs/robot.md)
    besides_at_most: int = field(default=6, metadata=within(0))
    # the "informative" rule: how much what an answer should teach the embedding weighs beside the
    # new facts a question should bring (the power of its entropy share; 0: the gain rule's choice)
    teach_weight: float = field(default=1.0, metadata=within(0, 10))
    # which tail to guess: "experience_first" (what the sighting shows, for the spatial relations,
    # else the embedding's best open tail) | "embedding" (always the embedding's, as in the method's paper)
    tail_rule: str = "experience_first"
    # how a class new to the embedding starts: "random" | "resemblance" (at the weighted mean of
    # the classes it resembles: where it was seen, its size, what people said; bt_robot.tree.resemble)
    new_class_init: str = "random"
    human: str = "simulated"  # who answers: a name in bt_robot.hri.kinds.HUMANS (simulated, terminal, web, ...)
    human_error_rate: float = field(default=0.0, metadata=within(0, 1))  # simulated human: share of wrong answers
    human_dont_know_rate: float = field(default=0.05, metadata=within(0, 1))  # simulated human: share of "I don't know"
    human_delay: tuple[float, float] = field(default=(1.0, 4.0), metadata=within(0, 3600))  # simulated human: answer delay, simulated seconds
    human_silence_rate: float = field(default=0.0, metadata=within(0, 1))  # simulated human: share of questions never answered
    human_lists: int = field(default=1, metadata=within(1, 20))  # simulated human: at most this many tails in one open answer (1: one, as before)
    # simulated human: judges every guess by what she knows (the household graph and the scene),
    # so a guess about what neither says anything on gets "no"; false: "I don't know" instead
    human_closed_world: bool = True
    answer_timeout: float = field(default=30.0, metadata=within(0, 86_400, lo_open=True))  # seconds to wait for an answer before moving on
    tick_seconds: float = field(default=0.5, metadata=within(0, 3600, lo_open=True))  # simulated seconds per tick
    training_sim_seconds: float = field(default=1800.0, metadata=within(0, 86_400))  # simulated time a training session takes (the clock waits for it)
    session_validation: str = "prior"  # early stopping of robot sessions: "prior" (THOR_U valid, measured best) | "none" (fixed epochs)
    session_epochs: int = field(default=40, metadata=within(1))  # epochs of a robot session (the most, with "prior" validation)
    min_confidence: float = field(default=0.5, metadata=within(0, 1))  # detections below this are ignored
    max_ticks: int = field(default=400_000, metadata=within(1))  # safety stop
    seed: int = 0
    # how many simulated people live in the home (each with the human_* rates), unless
    # [[members]] tables name them one by one (name, kind, error_rate, dont_know_rate)
    household: int = field(default=1, metadata=within(1))
    world: dict[str, Any] = field(default_factory=dict)
    kge: dict[str, Any] = field(default_factory=dict)
    # [belief]: model = "dawid_skene" (believe by evidence, bt_robot.belief) | "trust" (every
    # answer is a fact), and any field of bt_robot.belief.BeliefConfig
    belief: dict[str, Any] = field(default_factory=dict)
    members: list[dict[str, Any]] = field(default_factory=list)

    @property
    def prior_knowledge(self) -> PriorKnowledge:
        """The registered prior ``prior`` names (checked by :meth:`validate`)."""
        return PRIOR_KNOWLEDGE[self.prior]

    @property
    def validation(self) -> SessionValidation:
        """The registered session validation ``session_validation`` names (checked by :meth:`validate`)."""
        return SESSION_VALIDATIONS[self.session_validation]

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
        """Checks every choice this module owns and every range the fields declare, naming
        ``where`` and the key; returns self. The names the tree registers (``condition``,
        ``relation_rule``) are checked by the tree's registries (bt_robot.tree.context.check_settings)."""
        from bt_robot.hri.kinds import HUMANS

        HUMANS.check(self.human, "run.human", where)
        check_choice(self.tail_rule, TAIL_RULES, "run.tail_rule", where)
        check_choice(self.new_class_init, NEW_CLASS_INITS, "run.new_class_init", where)
        PRIOR_KNOWLEDGE.check(self.prior, "run.prior", where)
        SESSION_VALIDATIONS.check(self.session_validation, "run.session_validation", where)
        check_choice(self.belief_model, BELIEFS, "belief.model", where)
        try:
            self.belief_config()
            check_ranges(self, "run")
        except UserError as exc:
            raise UserError(f"{where}: {exc}") from None
        seen_names: set[str] = set()
        for i, m in enumerate(self.members):
            if not isinstance(m, dict):
                raise UserError(f"{where}: members[{i}] = {m!r} is not a table; expected [[members]] with name = \"...\"")
            for k in m:
                if k not in MEMBER_KEYS:
                    raise UserError(f"{where}: members[{i}]: unknown setting {k!r}" + did_you_mean(k, MEMBER_KEYS)
                                    + f" (known: {', '.join(MEMBER_KEYS)})")
            name = m.get("name")
            if not isinstance(name, str) or not name.strip():
                raise UserError(f"{where}: members[{i}] needs a name = \"...\"")
            if name in seen_names:
                raise UserError(f"{where}: members[{i}]: the name {name!r} is given twice")
            seen_names.add(name)
            HUMANS.check(m.get("kind", "simulated"), f"members[{i}] ({name}): kind", where)
            for k in ("error_rate", "dont_know_rate"):
                if k in m and (isinstance(m[k], bool) or not isinstance(m[k], (int, float)) or not 0 <= m[k] <= 1):
                    raise UserError(f"{where}: members[{i}] ({name}): {k} = {m[k]!r} must be a number between 0 and 1")
        if not isinstance(self.human_closed_world, bool):
            raise UserError(f"{where}: run.human_closed_world must be true or false, got {self.human_closed_world!r}")
        if not isinstance(self.worth_prior, str) or (
                self.worth_prior not in ("homes", "none") and not Path(self.worth_prior).expanduser().is_file()):
            raise UserError(f"{where}: run.worth_prior = {self.worth_prior!r} is neither \"homes\", \"none\" nor a "
                            "file (a table bt-robot experiment worth-prior wrote)"
                            + did_you_mean(str(self.worth_prior), ("homes", "none")))
        from bt_robot.caches import limit_bytes

        limit_bytes()  # a bad $BT_ROBOT_CACHE_MB is refused before the run starts, not at its first cache write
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
        lines = ["[run]"] + [f"{k} = {toml_value(v)}" for k, v in d.items()]
        for name, table in (("world", world), ("kge", kge), ("belief", belief)):
            lines += _toml_table(name, table)
        for m in members:
            lines += ["", "[[members]]"] + [f"{k} = {toml_value(v)}" for k, v in m.items()]
        return "\n".join(lines) + "\n"


def _toml_table(name: str, table: dict[str, Any]) -> list[str]:
    flat = {k: v for k, v in table.items() if not isinstance(v, dict)}
    nested = {k: v for k, v in table.items() if isinstance(v, dict)}
    lines = ["", f"[{name}]"] + [f"{k} = {toml_value(v)}" for k, v in flat.items()]
    for k, v in nested.items():
        lines += _toml_table(f"{name}.{k}", v)
    return lines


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
                raise UserError(f"{path}: {name} = {raw[name]!r} is {what(raw[name])}; expected a table [{name}]")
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
            raise UserError(f"{where}: unknown setting run.{k}" + did_you_mean(k, names))
    try:
        data = check_types(RunConfig, data, "run")
        from bt_robot.kge.config import KGEConfig  # neither imports torch nor sapien
        from bt_robot.world.config import world_config

        world_config(data.get("world", {}), int(data.get("seed", 0)))  # every key, type and range of [world]
        check_types(KGEConfig, data.get("kge", {}), "kge")
    except UserError as exc:
        raise UserError(f"{where}: {exc}") from None
    return RunConfig(**data).validate(where)
