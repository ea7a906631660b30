"""The settings of a :class:`~bt_robot.kge.learner.ContinualLearner`, in one dataclass."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from bt_robot.errors import UserError

OPTIMISERS = ("adagrad", "adam")
TRAININGS = ("1n", "kvsall", "negative")
LOSSES = ("ce", "bce")
REGULARISERS = ("n3", "l2", "none")
VALID_SCOPES = ("seen", "session")


@dataclass
class KGEConfig:
    """Model, training and continual-learning settings (defaults: see docs/kge.md).

    ``training``: ``"1n"`` (each triple scored against every entity, one target),
    ``"kvsall"`` (each (head, relation) query against every entity, all known tails as
    targets) or ``"negative"`` (``neg_samples`` corrupted tails per triple).
    ``strategy``: ``finetune``, ``offline``, ``l2``, ``ewc``, ``distill``, ``replay`` or a
    ``+``-joined combination of one data strategy (finetune / offline / replay) and
    regularisers (l2 / ewc / distill), e.g. ``"replay+ewc"``; ``cl_weight`` weighs the
    regularisers' penalty.
    ``replay_size`` bounds the replay buffer (a reservoir sample of earlier triples);
    ``replay_per_epoch`` > 0 replays only that many buffer triples per epoch (a fresh sample
    each epoch), which bounds the cost of a session; 0 replays the whole buffer every epoch.
    ``valid_scope``: early-stop on the validation triples of every session seen so far
    (``"seen"``) or of the current session only (``"session"``).
    ``session_lr_reset``: at the start of a session after the first, multiply the
    optimiser's accumulated state (Adagrad's squared-gradient sums, Adam's moments) by
    ``1 - session_lr_reset``: 1 restarts the adaptive step sizes, so a warm-started model
    learns a new session as fast as a fresh one; 0 keeps the state as it is.
    ``threads``: torch intra-op threads; 0 picks by graph size (``learner.choose_threads``):
    1 on small graphs (below 2,000,000 entity-floats), where two threads are slower; 2 on
    large ones, where two were faster (bench/bench_kge.py).
    """

    dim: int = 200
    reciprocal: bool = True
    init_scale: float = 0.1
    optimiser: str = "adagrad"
    lr: float = 0.1
    training: str = "1n"
    loss: str = "ce"
    label_smoothing: float = 0.0
    neg_samples: int = 32
    regulariser: str = "n3"
    reg_weight: float = 0.01
    dropout: float = 0.0
    batch_size: int = 128
    epochs: int = 200
    patience: int = 5
    eval_every: int = 1
    seed: int = 0
    strategy: str = "replay+distill"
    replay_size: int = 2000
    replay_per_epoch: int = 0
    cl_weight: float = 0.1
    valid_scope: str = "seen"
    session_lr_reset: float = 1.0
    threads: int = 0

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        def bad(name: str, value: object, right: str) -> UserError:
            return UserError(f"KGE config: {name}={value!r} is not valid; expected {right}")

        for name, allowed in (("optimiser", OPTIMISERS), ("training", TRAININGS), ("loss", LOSSES),
                              ("valid_scope", VALID_SCOPES), ("regulariser", REGULARISERS)):
            if getattr(self, name) not in allowed:
                raise bad(name, getattr(self, name), " or ".join(allowed))
        if not 0.0 <= self.session_lr_reset <= 1.0:
            raise bad("session_lr_reset", self.session_lr_reset, "a number in [0, 1]")
        for name in ("dim", "batch_size", "epochs", "patience", "eval_every"):
            if getattr(self, name) < 1:
                raise bad(name, getattr(self, name), "an integer >= 1")
        if not 0.0 <= self.dropout < 1.0:
            raise bad("dropout", self.dropout, "a number in [0, 1)")
        if not 0.0 <= self.label_smoothing < 1.0:
            raise bad("label_smoothing", self.label_smoothing, "a number in [0, 1)")
        from bt_robot.kge.strategy_names import parse_strategy

        parse_strategy(self.strategy)

    def as_dict(self) -> dict[str, object]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, object]) -> KGEConfig:
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise UserError(f"KGE config: unknown setting(s) {unknown}; known: {sorted(names)}")
        return cls(**d)  # type: ignore[arg-type]
