"""ContinualLearner: the model, its vocabularies, optimiser and continual strategy in one object.

Typical use (the robot runs ``learn_session`` in a worker thread)::

    learner = ContinualLearner(KGEConfig())
    result = learner.learn_session(train, valid, filter_triples=all_known, progress=print)
    learner.predict_tails("mug.o", "ObjInRoom", k=3)
    learner.save("models/kge"); learner = ContinualLearner.load("models/kge")
"""

from __future__ import annotations

import dataclasses
import json
import logging
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import repeat
from pathlib import Path

import numpy as np
import torch

from bt_robot.errors import UserError
from bt_robot.kge.config import MEMBERS_DIR, KGEConfig, ValidScope
from bt_robot.kge.evaluation import FilterIndex, Metrics, evaluate
from bt_robot.kge.models import model_class
from bt_robot.kge.models.base import Model
from bt_robot.kge.objectives import objective
from bt_robot.kge.optimisers import TableOptimiser, make_optimiser
from bt_robot.kge.results import Prediction, SessionResult
from bt_robot.kge.strategies import Strategy
from bt_robot.kge.training import batch_loss, make_examples, train
from bt_robot.kge.triples import Side, Triple, Vocabulary, check_known, kind_of, unique_rows

__all__ = ["ContinualLearner", "Prediction", "SessionResult", "choose_threads"]

log = logging.getLogger(__name__)
_THREAD_LOCK = threading.Lock()
SMALL_GRAPH = 2_000_000  # entities x dim below which one thread always beat two (bench/bench_kge.py)
LARGE_THREADS = 2  # above it: 2 threads were faster on an FB15k-237-sized graph (bench/bench_kge.py)


@dataclass
class _Known:
    triples: set[tuple[int, int, int]] = field(default_factory=set)
    tail_kinds: dict[int, set[str | None]] = field(default_factory=lambda: defaultdict(set))
    head_kinds: dict[int, set[str | None]] = field(default_factory=lambda: defaultdict(set))
    tails: dict[int, set[int]] = field(default_factory=lambda: defaultdict(set))
    heads: dict[int, set[int]] = field(default_factory=lambda: defaultdict(set))


def _make_optimiser(cfg: KGEConfig, params: Iterable[torch.nn.Parameter]) -> TableOptimiser:
    return make_optimiser(cfg.optimiser, params, cfg.lr)


def choose_threads(cfg: KGEConfig, n_entities: int) -> int:
    """Torch threads for a graph of ``n_entities``: ``cfg.threads``, or by size when it is 0."""
    if cfg.threads > 0:
        return cfg.threads
    return 1 if n_entities * cfg.dim < SMALL_GRAPH else LARGE_THREADS


ENSEMBLE_SEED_STEP = 1000
"""Member ``i`` of an ensemble trains from seed ``seed + i * ENSEMBLE_SEED_STEP``."""


def member_config(config: KGEConfig, i: int) -> KGEConfig:
    """The settings of an ensemble's member ``i`` (1, 2, ...): the same, from its own seed, alone."""
    return dataclasses.replace(config, seed=config.seed + i * ENSEMBLE_SEED_STEP, ensemble=1)


class MeanScores:
    """An ensemble's scores: the mean of its members' (each a :class:`Model` over the same
    entities and relations, in the same order). Ranking by the mean score is ranking by the mean
    of the members' log-softmax over the entities (each member's log-normaliser is one constant
    per query), so a softmax of it over candidates is the members' normalised geometric mean."""

    def __init__(self, members: Sequence[Model]) -> None:
        self.members = list(members)

    def score_tails(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """The members' mean score of every entity as the tail of each (h, r)."""
        return torch.stack([m.score_tails(h, r) for m in self.members]).mean(0)

    def score_heads(self, t: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """The members' mean score of every entity as the head of each (?, r, t)."""
        return torch.stack([m.score_heads(t, r) for m in self.members]).mean(0)


class ContinualLearner:
    """ANALOGY embeddings learnt in sessions, with growing vocabularies and a continual strategy.

    Attributes: ``config``, ``model`` (a :class:`~bt_robot.kge.models.base.Model`, ``config.model``), ``entities`` / ``relations`` (name
    lists), ``session`` (number of sessions learnt), ``strategy``.
    """

    def __init__(self, config: KGEConfig | None = None, *, members: bool = True) -> None:
        """``members`` False: an ensemble's other members are not made (:meth:`load` reads them)."""
        self.config = config or KGEConfig()
        self.gen = torch.Generator().manual_seed(self.config.seed)
        self.ent_vocab = Vocabulary("entity")
        self.rel_vocab = Vocabulary("relation")
        self.model = self._new_model(0, 0)
        self.optimiser = _make_optimiser(self.config, self.model.parameters())
        self.strategy = Strategy.from_config(self.config)
        self.session = 0
        self._known = _Known()
        self.history: list[SessionResult] = []
        self._valid_seen: list[Triple] = []
        self._lock = threading.RLock()
        # an ensemble's other members: learners of the same settings from their own seeds, fed
        # the same names and sessions; predictions and evaluation average the members' scores
        self.others: list[ContinualLearner] = [ContinualLearner(member_config(self.config, i))
                                               for i in range(1, self.config.ensemble if members else 1)]

    # -- names -----------------------------------------------------------------------
    @property
    def entities(self) -> list[str]:
        """Entity names, by id."""
        return list(self.ent_vocab.names)

    @property
    def relations(self) -> list[str]:
        """Relation names, by id."""
        return list(self.rel_vocab.names)

    def _ids(self, triples: Sequence[Triple]) -> np.ndarray:
        out = np.empty((len(triples), 3), dtype=np.int64)
        if len(triples):
            e, r = self.ent_vocab.index.__getitem__, self.rel_vocab.index.__getitem__
            hs, rs, ts = zip(*triples)
            out[:, 0], out[:, 1], out[:, 2] = list(map(e, hs)), list(map(r, rs)), list(map(e, ts))
        return out

    def _filter_ids(self, triples: Sequence[Triple] | None) -> np.ndarray:
        """The id rows of the triples whose three names are known (in order; the others left out)."""
        if not triples:
            return np.zeros((0, 3), dtype=np.int64)
        e, r = self.ent_vocab.index.get, self.rel_vocab.index.get
        hs, rs, ts = zip(*triples)
        n = len(hs)
        out = np.empty((n, 3), dtype=np.int64)  # -1: a name not known (ids are >= 0)
        out[:, 0] = np.fromiter(map(e, hs, repeat(-1)), np.int64, n)
        out[:, 1] = np.fromiter(map(r, rs, repeat(-1)), np.int64, n)
        out[:, 2] = np.fromiter(map(e, ts, repeat(-1)), np.int64, n)
        return out[(out >= 0).all(1)]

    # -- growth ------------------------------------------------------------------------
    def add_entities(self, names: Iterable[str],
                     like: Mapping[str, Sequence[tuple[str, float]]] | None = None) -> list[str]:
        """Give each new name an embedding row; earlier rows and optimiser state are kept.

        ``like``: for a new name, the known entities it resembles with a weight each
        (``{name: [(neighbour, weight), ...]}``): its row starts at the weighted mean of theirs
        instead of at random (Daruna et al.'s ISI idea). A name already known keeps its row.
        """
        with self._lock:
            names = list(names)
            rows = self._like_rows(set(names), like or {})
            new = self.ent_vocab.add(names)
            self._grow()
            fresh = set(new)
            self.model.init_entities_like({self.ent_vocab.index[n]: r for n, r in rows.items() if n in fresh})
            for other in self.others:
                other.add_entities(names, like)
            return new

    def _like_rows(self, names: set[str], like: Mapping[str, Sequence[tuple[str, float]]]) -> dict[str, list[tuple[int, float]]]:
        """``like`` as row ids of entities known before this call (a UserError naming the name,
        the neighbour and what is wrong otherwise); names without neighbours are left out."""
        index = self.ent_vocab.index
        out: dict[str, list[tuple[int, float]]] = {}
        for name, pairs in like.items():
            if name not in names:
                raise UserError(f"add_entities: like names {name!r}, which is not among the names added")
            rows = []
            for other, w in pairs:
                if other not in index:
                    raise UserError(f"add_entities: {name!r} is like {other!r}, which the embedding does not know")
                if not float(w) > 0:
                    raise UserError(f"add_entities: {name!r} is like {other!r} with weight {w!r}; a weight must be > 0")
                rows.append((index[other], float(w)))
            if rows:
                out[name] = rows
        return out

    def add_relations(self, names: Iterable[str]) -> list[str]:
        """Give each new relation its rows; earlier rows and optimiser state are kept."""
        with self._lock:
            names = list(names)
            new = self.rel_vocab.add(names)
            self._grow()
            for other in self.others:
                other.add_relations(names)
            return new

    def _grow(self) -> None:
        n_e, n_r = len(self.ent_vocab), len(self.rel_vocab)
        if n_e == self.model.n_entities and n_r == self.model.n_relations:
            return
        state = self.optimiser.state_dict()
        old = self.model.grow(n_e, n_r, self.gen)
        self.optimiser = _make_optimiser(self.config, self.model.parameters())
        sizes = [self.model.n_entities, self.model.n_relations, self.model.rel_inv.shape[0]]
        olds = [old["ent"], old["rel"], old["rel_inv"]]
        for i, st in state["state"].items():
            for k, v in list(st.items()):
                if torch.is_tensor(v) and v.dim() >= 1 and v.shape[0] == olds[i] and sizes[i] > olds[i]:
                    pad = v.new_zeros((sizes[i] - olds[i],) + tuple(v.shape[1:]))
                    st[k] = torch.cat([v, pad], 0)
        self.optimiser.load_state_dict(state)

    def _new_model(self, n_entities: int, n_relations: int) -> Model:
        """A fresh model of ``config.model`` (rows drawn from the learner's generator)."""
        c = self.config
        return model_class(c.model)(n_entities, n_relations, c.dim, c.reciprocal, c.init_scale, self.gen)

    def _reinitialise(self) -> None:
        self.model = self._new_model(len(self.ent_vocab), len(self.rel_vocab))
        self.optimiser = _make_optimiser(self.config, self.model.parameters())

    # -- learning ----------------------------------------------------------------------
    def learn_session(self, train_triples: Sequence[Triple], valid: Sequence[Triple] | None = None,
                      filter_triples: Sequence[Triple] | None = None,
                      progress: Callable[[str], None] | None = None,
                      should_stop: Callable[[], bool] | None = None) -> SessionResult:
        """Grow the vocabularies with ``train_triples``' names, then train one session.

        ``valid`` (early stopping on its filtered MRR; triples with names not in the vocabulary
        are skipped and counted) and ``filter_triples`` (all known true triples, for filtered
        ranking; train + valid when None) are optional. Safe to run in a worker thread;
        ``should_stop`` is polled every epoch to cancel.
        """
        train_triples = [tuple(x) for x in train_triples]  # type: ignore[misc]
        if not train_triples:
            raise UserError("learn_session: the training split is empty")
        with self._lock:
            t0 = time.perf_counter()
            n_e0, n_r0 = len(self.ent_vocab), len(self.rel_vocab)
            self.ent_vocab.add([x for h, _, t in train_triples for x in (h, t)])  # first-seen order, as per triple
            self.rel_vocab.add([r for _, r, _ in train_triples])
            if self.strategy.reinitialise:
                self._reinitialise()
            else:
                self._grow()
                if self.session > 0 and self.config.session_lr_reset > 0:
                    self.optimiser.scale_state(1.0 - self.config.session_lr_reset)
            new = unique_rows(self._ids(train_triples))
            data, replay = self.strategy.session_triples(new)
            cur_valid: list[Triple] = [(h, r, t) for h, r, t in valid] if valid else []
            if ValidScope(self.config.valid_scope) is ValidScope.SEEN:
                self._valid_seen = list(dict.fromkeys(self._valid_seen + cur_valid))
                cur_valid = self._valid_seen
            v_ids = self._filter_ids(cur_valid)
            skipped = len(cur_valid) - v_ids.shape[0]
            filt = None  # without validation triples nothing is ranked: no filter to build
            if v_ids.shape[0]:
                known = np.array(sorted(self._known.triples), dtype=np.int64).reshape(-1, 3)
                filt = FilterIndex(np.concatenate([self._filter_ids(filter_triples), new, v_ids, known]))
            nthreads = choose_threads(self.config, len(self.ent_vocab))
            if torch.get_num_threads() != nthreads:
                with _THREAD_LOCK:
                    torch.set_num_threads(nthreads)
            label = f"session {self.session + 1} "
            cfg = self.config
            if self.session > 0 and not self.strategy.reinitialise:
                warm = {name: getattr(cfg, "warm_" + name) for name in ("patience", "eval_every", "batch_size")
                        if getattr(cfg, "warm_" + name) > 0}
                if warm:
                    cfg = dataclasses.replace(cfg, **warm)
            res = train(self.model, self.optimiser, data, cfg, self.gen, v_ids, filt,
                        self.strategy.penalty_fn(), progress, should_stop, label, replay)
            self.strategy.after_session(self.model, new, self.gen, lambda: self._squared_grads(data))
            self._remember(new)
            self.session += 1
            for other in self.others:  # the other members: the same session, each from its own seed
                other.learn_session(train_triples, valid, filter_triples, None, should_stop)
            out = SessionResult(self.session, res.epochs_run, res.best_epoch, res.loss, res.valid_mrr,
                                res.valid_hits10, time.perf_counter() - t0, len(self.ent_vocab) - n_e0,
                                len(self.rel_vocab) - n_r0, int(data.shape[0]) + (0 if replay is None else int(replay.shape[0])),
                                res.stopped, skipped, res.n_trained)
            self.history.append(out)
            summary = (f"session {self.session}: {res.stopped} after {res.epochs_run} epochs, best epoch "
                       f"{res.best_epoch}, {out.seconds:.2f} s, {out.n_new_entities} new entities, "
                       f"{out.n_train_triples} training triples")
            log.info(summary)
            if progress:
                progress(summary)
            return out

    def scorer(self) -> Model | MeanScores:
        """What ranks and predicts: the model, or an ensemble's mean of its members' scores."""
        if not self.others:
            return self.model
        return MeanScores([self.model] + [o.model for o in self.others])

    def _squared_grads(self, triples: np.ndarray) -> dict[str, torch.Tensor]:
        """Diagonal empirical Fisher: mean squared gradient of the loss over batches of ``triples``."""
        ex = make_examples(triples, self.model.n_relations, objective(self.config).training.kvsall)
        acc = {n: torch.zeros_like(p) for n, p in self.model.named_parameters()}
        n_b = 0
        for lo in range(0, len(ex), self.config.batch_size):
            idx = torch.arange(lo, min(lo + self.config.batch_size, len(ex)))
            self.model.zero_grad(set_to_none=True)
            batch_loss(self.model, ex, idx, self.config, self.gen).backward()
            for n, p in self.model.named_parameters():
                if p.grad is not None:
                    acc[n] += p.grad ** 2
            n_b += 1
        self.model.zero_grad(set_to_none=True)
        return {n: a / max(n_b, 1) for n, a in acc.items()}

    def _remember(self, ids: np.ndarray) -> None:
        """Known triples, and per relation its tails, heads and their kinds (each entity's kind read once)."""
        if not ids.shape[0]:
            return
        names = self.ent_vocab.names
        k = self._known
        k.triples.update(map(tuple, ids.tolist()))
        ents_all = np.sort(ids[:, [0, 2]], axis=None)
        kinds = {i: kind_of(names[i]) for i in ents_all[np.r_[True, ents_all[1:] != ents_all[:-1]]].tolist()}.__getitem__
        for col, ents, ent_kinds in ((2, k.tails, k.tail_kinds), (0, k.heads, k.head_kinds)):
            pairs = unique_rows(ids[:, [1, col]])  # (relation, entity), sorted: per relation ascending
            cuts = (np.flatnonzero(pairs[1:, 0] != pairs[:-1, 0]) + 1).tolist()
            rels, es = pairs[[0, *cuts], 0].tolist(), pairs[:, 1].tolist()
            for r, lo, hi in zip(rels, [0, *cuts], [*cuts, len(es)]):
                ents[r].update(es[lo:hi])
                ent_kinds[r].update(map(kinds, es[lo:hi]))

    def forget(self, triples: Sequence[Triple]) -> int:
        """Retracted facts: no longer replayed or retrained by the continual strategy (what the
        model learnt from them fades with the sessions that follow). Returns the rows dropped."""
        e, r = self.ent_vocab.index, self.rel_vocab.index
        known = [(h, rel, t) for h, rel, t in triples if h in e and t in e and rel in r]
        if not known:
            return 0
        for other in self.others:
            other.forget(known)
        return self.strategy.forget(self._ids(known))

    # -- evaluation --------------------------------------------------------------------
    def evaluate(self, triples: Sequence[Triple], filter_triples: Sequence[Triple] | None = None,
                 candidates_by_relation: Mapping[str, Iterable[str]] | None = None,
                 head_candidates_by_relation: Mapping[str, Iterable[str]] | None = None) -> Metrics:
        """Filtered MRR, MR, Hits@1/3/10 (both sides, fair ties), per relation too.

        A triple with a name never seen in training raises :class:`UserError` with the count
        and examples. ``candidates_by_relation`` limits the ranked tails per relation
        (``head_candidates_by_relation`` the heads); the true answer always stays a candidate.
        """
        triples = [tuple(x) for x in triples]  # type: ignore[misc]
        if not triples:
            raise UserError("evaluate: the split to evaluate is empty")
        with self._lock:
            check_known(triples, self.ent_vocab, self.rel_vocab, "evaluation split")
            ids = self._ids(triples)
            filt = FilterIndex(np.concatenate([self._filter_ids(filter_triples), ids]))
            return evaluate(self.scorer(), ids, filt, self.rel_vocab.names, self._masks(candidates_by_relation),
                            self._masks(head_candidates_by_relation))

    def _masks(self, by_rel: Mapping[str, Iterable[str]] | None) -> dict[int, torch.Tensor] | None:
        if not by_rel:
            return None
        out = {}
        for rname, ents in by_rel.items():
            if rname in self.rel_vocab:
                mask = torch.zeros(len(self.ent_vocab), dtype=torch.bool)
                mask[[self.ent_vocab.index[e] for e in ents if e in self.ent_vocab]] = True
                out[self.rel_vocab.index[rname]] = mask
        return out

    def range_candidates(self, relation: str, side: str = Side.TAIL) -> list[str]:
        """Entities of the kinds seen on that side of ``relation`` (``"tail"`` or ``"head"``; by name
        suffix), else those seen there."""
        side = Side(side)
        rid = self.rel_vocab.id(relation)
        kinds = side.pick(self._known.tail_kinds, self._known.head_kinds).get(rid, set())
        if kinds and None not in kinds:
            return [e for e in self.ent_vocab.names if kind_of(e) in kinds]
        seen = side.pick(self._known.tails, self._known.heads).get(rid, set())
        return [self.ent_vocab.names[i] for i in sorted(seen)] or list(self.ent_vocab.names)

    # -- prediction --------------------------------------------------------------------
    def predict_tails(self, head: str, relation: str, k: int = 5, candidates: Iterable[str] | None = None,
                      known: set[tuple[str, str, str]] | None = None) -> list[Prediction]:
        """Best ``k`` tails for (head, relation, ?), among ``candidates`` (default: the relation's range kind)."""
        return self._predict(head, relation, Side.TAIL, k, candidates, known)

    def predict_heads(self, tail: str, relation: str, k: int = 5, candidates: Iterable[str] | None = None,
                      known: set[tuple[str, str, str]] | None = None) -> list[Prediction]:
        """Best ``k`` heads for (?, relation, tail), among ``candidates`` (default: the relation's domain kind)."""
        return self._predict(tail, relation, Side.HEAD, k, candidates, known)

    def tail_probabilities(self, head: str, relation: str, candidates: Iterable[str] | None = None) -> dict[str, float]:
        """The model's distribution over the tails of (head, relation, ?): a softmax of the scores
        over ``candidates`` (default: the relation's range kind), known tails included. The model
        is trained with a softmax over the entities, so this is the share of its belief each
        candidate gets; a tail the known ones leave little to is an unlikely further answer."""
        return self._probabilities(head, relation, Side.TAIL, candidates)

    def head_probabilities(self, tail: str, relation: str, candidates: Iterable[str] | None = None) -> dict[str, float]:
        """The same over the heads of (?, relation, tail) (default candidates: the relation's domain
        kind), from the reciprocal relation's scores."""
        return self._probabilities(tail, relation, Side.HEAD, candidates)

    def _candidate_ids(self, relation: str, side: Side, candidates: Iterable[str] | None) -> tuple[list[str], list[int]]:
        """The candidate names (default: the relation's range / domain kind) and their ids."""
        cands = list(candidates) if candidates is not None else self.range_candidates(relation, side)
        return cands, [self.ent_vocab.id(c) for c in cands]

    def _candidate_scores(self, a: int, r: int, side: Side, cid: list[int]) -> torch.Tensor:
        """The model's scores of candidate ids ``cid`` for ``(a, r, ?)`` (the tail side) or ``(?, r, a)``."""
        with torch.no_grad():
            ta, tr = torch.tensor([a]), torch.tensor([r])
            scorer = self.scorer()
            row = side.pick(scorer.score_tails, scorer.score_heads)(ta, tr)[0]
            return row[torch.tensor(cid, dtype=torch.long)]

    def _probabilities(self, anchor: str, relation: str, side: Side, candidates: Iterable[str] | None) -> dict[str, float]:
        with self._lock:
            cands, cid = self._candidate_ids(relation, side, candidates)
            if not cands:
                return {}
            a, r = self.ent_vocab.id(anchor), self.rel_vocab.id(relation)
            p = torch.softmax(self._candidate_scores(a, r, side, cid), 0)
            return dict(zip(cands, p.tolist()))

    def _predict(self, anchor: str, relation: str, side: Side, k: int, candidates: Iterable[str] | None,
                 known: set[tuple[str, str, str]] | None) -> list[Prediction]:
        with self._lock:
            a = self.ent_vocab.id(anchor)
            r = self.rel_vocab.id(relation)
            _, cid = self._candidate_ids(relation, side, candidates)
            sc = torch.sigmoid(self._candidate_scores(a, r, side, cid))
            order = torch.argsort(sc, descending=True, stable=True)[:k].tolist()
            out = []
            names = self.ent_vocab.names
            for j in order:
                e = cid[j]
                trip_ids = side.pick((a, r, e), (e, r, a))
                trip = (names[trip_ids[0]], relation, names[trip_ids[2]])
                is_known = trip in known if known is not None else trip_ids in self._known.triples
                out.append(Prediction(names[e], float(sc[j]), is_known))
            return out

    # -- checkpoints -------------------------------------------------------------------
    def save(self, directory: str | Path) -> Path:
        """Write ``state.pt`` and ``config.json`` into ``directory`` (created)."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        with self._lock:
            state = {
                "model": {n: p.detach().clone() for n, p in self.model.named_parameters()},
                "optimiser": self.optimiser.state_dict(),
                "entities": list(self.ent_vocab.names), "relations": list(self.rel_vocab.names),
                "strategy": self.strategy.state_dict(), "session": self.session,
                "rng": self.gen.get_state(), "known": sorted(self._known.triples),
                "history": [vars(h) for h in self.history], "valid_seen": list(self._valid_seen),
            }
            torch.save(state, d / "state.pt")
            (d / "config.json").write_text(json.dumps(self.config.as_dict(), indent=2) + "\n")
            for i, other in enumerate(self.others, 1):
                other.save(d / MEMBERS_DIR / str(i))
        return d

    @classmethod
    def load(cls, directory: str | Path) -> ContinualLearner:
        """The learner :meth:`save` wrote into ``directory`` (same predictions, same continued training)."""
        d = Path(directory)
        if not (d / "state.pt").is_file() or not (d / "config.json").is_file():
            raise UserError(f"{d}: not a saved KGE model (expected state.pt and config.json)")
        try:
            cfg = KGEConfig.from_dict(json.loads((d / "config.json").read_text()))
        except json.JSONDecodeError as exc:
            raise UserError(f"{d / 'config.json'}:{exc.lineno}: not valid JSON ({exc.msg})") from None
        state = torch.load(d / "state.pt", weights_only=False)
        self = cls(cfg, members=False)  # the members are read below
        self.ent_vocab = Vocabulary("entity", list(state["entities"]))
        self.rel_vocab = Vocabulary("relation", list(state["relations"]))
        m = state["model"]
        self.model = model_class(cfg.model)(0, 0, cfg.dim, cfg.reciprocal, cfg.init_scale)
        self.model.load_tables({n: t.clone() for n, t in m.items()})
        self.optimiser = _make_optimiser(cfg, self.model.parameters())
        self.optimiser.load_state_dict(state["optimiser"])
        self.strategy.load_state_dict(state["strategy"])
        self.session = int(state["session"])
        self.gen.set_state(state["rng"])
        self._remember(np.array(state["known"], dtype=np.int64).reshape(-1, 3))
        self.history = [SessionResult(**h) for h in state["history"]]
        self._valid_seen = [(h, r, t) for h, r, t in state.get("valid_seen", [])]
        for i in range(1, cfg.ensemble):
            if not (d / MEMBERS_DIR / str(i) / "state.pt").is_file():
                raise UserError(f"{d}: an ensemble of {cfg.ensemble} members, but member {i} "
                                f"({d / MEMBERS_DIR / str(i)}) is missing")
            self.others.append(ContinualLearner.load(d / MEMBERS_DIR / str(i)))
        return self
