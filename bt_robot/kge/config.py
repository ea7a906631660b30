"""The settings of a :class:`~bt_robot.kge.learner.ContinualLearner`, in one dataclass."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from enum import StrEnum

from bt_robot.errors import UserError
from bt_robot.kge import objectives

OPTIMISERS = ("adagrad", "adam")  # bt_robot/kge/optimisers.py's registry (it imports torch; a test checks the two)
TRAININGS = tuple(objectives.TRAININGS)
LOSSES = tuple(objectives.LOSSES)
REGULARISERS = tuple(objectives.PENALTIES)
MATMUL_PRECISIONS = ("float32", "bfloat16")  # bt_robot/kge/fast.py's MATMUL_DTYPES (it imports torch; a test checks the two)


class ValidScope(StrEnum):
    """Early stopping on the validation triples of every session seen so far, or of this one."""

    SEEN = "seen"
    SESSION = "session"


class DistillQueries(StrEnum):
    """A separate distillation batch's queries: the replay buffer's own, or random earlier pairs."""

    BUFFER = "buffer"
    RANDOM = "random"


class DistillOver(StrEnum):
    """Distillation's softmax: over every entity (new ones at 0), or the earlier ones only."""

    ALL = "all"
    EARLIER = "earlier"


class DistillMode(StrEnum):
    """Distillation merged into the training batch, or a separate batch."""

    MERGED = "merged"
    BATCH = "batch"


VALID_SCOPES = tuple(ValidScope)
DISTILL_QUERIES = tuple(DistillQueries)
DISTILL_OVER = tuple(DistillOver)
DISTILL_MODES = tuple(DistillMode)


MEMBERS_DIR = "members"
"""Where a saved ensemble keeps its other members (``<dir>/members/1``, ...; the first is ``<dir>`` itself)."""


@dataclass
class KGEConfig:
    """Model, training and continual-learning settings (defaults: see docs/kge.md).

    ``model``: the score function, a name of :data:`bt_robot.kge.models.MODEL_NAMES`
    (``analogy``, the default; ``complex``; ``distmult``; ``rescal``).

    ``training``: ``"1n"`` (each triple scored against every entity, one target),
    ``"kvsall"`` (each (head, relation) query against every entity, all known tails as
    targets) or ``"negative"`` (``neg_samples`` corrupted tails per triple).
    ``strategy``: one data strategy (finetune / offline / replay) ``+``-joined with any of the
    registered regularisers (``bt_robot.kge.regularisers.REGISTRY``: l2 / ewc / distill), e.g.
    ``"replay+ewc"``; a lone regulariser means finetune with it; ``cl_weight`` weighs the
    regularisers' penalty.
    ``replay_size`` bounds the replay buffer (a reservoir sample of earlier triples);
    ``replay_per_epoch`` > 0 replays only that many buffer triples per epoch (a fresh sample
    each epoch), which bounds the cost of a session; 0 replays the whole buffer every epoch.
    ``distill_mode``: ``"merged"`` (learning without forgetting's own form): each training row
    whose (entity, relation) existed before the session is trained on ``(y + w p_teacher) /
    (1 + w)`` scaled by ``1 + w``, i.e. its cross-entropy plus ``w * KL(p_teacher || p)``, the
    teacher's rows computed once per session, at no extra forward or backward pass (the fast
    path's loss: reciprocal, cross-entropy, 1-N / KvsAll, no dropout; other configurations use
    the separate batch); ``"batch"``: a separate distillation batch of earlier queries, for which
    ``distill_queries`` (the replay buffer's own queries, ``"buffer"``, random pairs when there is
    no buffer; or random earlier (entity, relation) pairs, ``"random"``) and ``distill_every``
    (one distillation batch per that many training batches) apply.  ``distill_over``: the
    softmax over every entity, new ones given probability 0 by the teacher (``"all"``; merged
    needs it), or over the earlier entities only (``"earlier"``, batch mode).
    ``warm_patience`` / ``warm_batch_size`` / ``warm_eval_every`` > 0: the patience / batch size /
    validation period of a session that starts from the previous session's model (not the
    first, not offline); 0 uses ``patience`` / ``batch_size`` / ``eval_every``.
    The continual defaults (``replay_per_epoch=600``, merged distillation with ``cl_weight=1``,
    ``warm_patience=2``, ``warm_batch_size=256``) were chosen on THOR_U's 6-session protocol
    (docs/kge.md): over 3 seeds (the ``experiment sessions`` command) MRR over seen sessions
    about 97% of offline retraining's, forgetting under 0.02, well under half of offline's
    seconds per session (measured figures in docs/kge.md; the separate-batch default before,
    ``cl_weight=2``, ``warm_patience=3``, batch 128, took about offline's seconds).  Warm batches
    of 256 are cheaper because a batch's time on a small graph is mostly per-operator overhead.
    They were first picked on that protocol's test matrices; an Optuna study on its validation
    matrices (bench/bench_kge_continual_tune.py, seeds 0-1) kept them (docs/kge.md).
    The first session, and so the standard single-session setting, trains as before.
    ``valid_scope``: early-stop on the validation triples of every session seen so far
    (``"seen"``) or of the current session only (``"session"``).
    ``session_lr_reset``: at the start of a session after the first, multiply the
    optimiser's accumulated state (Adagrad's squared-gradient sums, Adam's moments) by
    ``1 - session_lr_reset``: 1 restarts the adaptive step sizes, so a warm-started model
    learns a new session as fast as a fresh one; 0 keeps the state as it is.
    ``threads``: torch intra-op threads; 0 picks by graph size (``learner.choose_threads``):
    1 on small graphs (below 2,000,000 entity-floats), where two threads are slower; 2 on
    large ones, where two were faster (bench/bench_kge.py).
    ``fast``: train the configurations :mod:`bt_robot.kge.fast` covers with its hand-written
    gradient and direct optimiser step; False: the plain autograd path everywhere (the
    reference; the same results to float rounding, tests/kge/test_fast.py).
    ``sparse``: negative sampling with Adagrad steps only the rows a batch used
    (:mod:`bt_robot.kge.sparse`; the same results bit for bit); False: every row every batch.
    ``matmul_precision``: the operands of the fast path's three (batch x entities x dim) matrix
    products (1-N and KvsAll with the hand-written gradient): ``"float32"`` (the default) or
    ``"bfloat16"`` (rounded once per batch, float32 accumulation; parameters, optimiser state,
    softmax and loss stay float32; evaluation is float32 either way): several times faster on a
    CPU with AVX512-BF16 on a large graph, at the same MRR in docs/kge.md's measurements
    ("Mixed precision").  The autograd path (``fast=False``, or a configuration the fast path
    does not cover) is float32 whatever this says.
    ``ensemble``: members trained independently, each from its own seed
    (:func:`bt_robot.kge.learner.member_config`) on the same sessions; ranking and predictions
    use the mean of their scores (:class:`bt_robot.kge.learner.MeanScores`); 1: one model.
    """

    model: str = "analogy"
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
    replay_per_epoch: int = 600
    cl_weight: float = 1.0
    distill_queries: str = "buffer"
    distill_over: str = "all"
    distill_every: int = 2
    distill_mode: str = "merged"
    valid_scope: str = "seen"
    session_lr_reset: float = 1.0
    warm_patience: int = 2
    warm_eval_every: int = 0
    warm_batch_size: int = 256
    threads: int = 0
    fast: bool = True
    sparse: bool = True
    matmul_precision: str = "float32"
    ensemble: int = 1

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`UserError` naming the first setting out of range."""
        def bad(name: str, value: object, right: str) -> UserError:
            return UserError(f"KGE config: {name}={value!r} is not valid; expected {right}")

        for name, allowed in (("optimiser", OPTIMISERS), ("training", TRAININGS), ("loss", LOSSES),
                              ("valid_scope", VALID_SCOPES), ("regulariser", REGULARISERS),
                              ("distill_queries", DISTILL_QUERIES), ("distill_over", DISTILL_OVER),
                              ("distill_mode", DISTILL_MODES), ("matmul_precision", MATMUL_PRECISIONS)):
            if getattr(self, name) not in allowed:
                raise bad(name, getattr(self, name), " or ".join(allowed))
        if DistillMode(self.distill_mode) is DistillMode.MERGED and DistillOver(self.distill_over) is not DistillOver.ALL:
            raise UserError("KGE config: distill_mode='merged' distils in the training batch's softmax over "
                            "every entity; distill_over='earlier' needs distill_mode='batch'")
        for name, what in (("warm_patience", "patience"), ("warm_eval_every", "eval_every"),
                           ("warm_batch_size", "batch_size")):
            if getattr(self, name) < 0:
                raise bad(name, getattr(self, name), f"an integer >= 0 (0: {what})")
        if not 0.0 <= self.session_lr_reset <= 1.0:
            raise bad("session_lr_reset", self.session_lr_reset, "a number in [0, 1]")
        for name in ("dim", "batch_size", "epochs", "patience", "eval_every", "distill_every", "neg_samples", "ensemble"):
            if getattr(self, name) < 1:
                raise bad(name, getattr(self, name), "an integer >= 1")
        zero_means = {"replay_per_epoch": " (0: the whole buffer)", "threads": " (0: by graph size)"}
        for name in ("replay_size", "replay_per_epoch", "threads"):
            if getattr(self, name) < 0:
                raise bad(name, getattr(self, name), "an integer >= 0" + zero_means.get(name, ""))
        for name in ("fast", "sparse"):
            if not isinstance(getattr(self, name), bool):
                raise bad(name, getattr(self, name), "true or false")
        for name in ("lr", "init_scale"):
            if not getattr(self, name) > 0:
                raise bad(name, getattr(self, name), "a number > 0")
        for name in ("reg_weight", "cl_weight"):
            if not getattr(self, name) >= 0:
                raise bad(name, getattr(self, name), "a number >= 0")
        if not 0.0 <= self.dropout < 1.0:
            raise bad("dropout", self.dropout, "a number in [0, 1)")
        if not 0.0 <= self.label_smoothing < 1.0:
            raise bad("label_smoothing", self.label_smoothing, "a number in [0, 1)")
        from bt_robot.kge.models import MODEL_NAMES
        from bt_robot.kge.strategy_names import parse_strategy

        if self.model not in MODEL_NAMES:
            raise bad("model", self.model, " or ".join(MODEL_NAMES) + " (bt_robot/kge/models/)")

        parse_strategy(self.strategy)

    def as_dict(self) -> dict[str, object]:
        """The settings as a plain dict (``config.json``)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, object]) -> KGEConfig:
        """The config of a dict such as :meth:`as_dict`'s; unknown keys are a :class:`UserError`."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise UserError(f"KGE config: unknown setting(s) {unknown}; known: {sorted(names)}")
        return cls(**d)  # type: ignore[arg-type]
