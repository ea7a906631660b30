"""Filtered ranking with fair ties on a tiny graph with hand-set scores."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from bt_robot.kge.evaluation import FilterIndex, evaluate, fair_ranks
from bt_robot.kge.models.analogy import Analogy


def test_fair_ranks_ties_count_half() -> None:
    scores = torch.tensor([[1.0, 1.0, 1.0, 1.0], [3.0, 2.0, 2.0, 0.0], [5.0, 1.0, 1.0, 9.0]])
    ranks = fair_ranks(scores, torch.tensor([0, 1, 0]))
    assert ranks.tolist() == [2.5, 2.5, 2.0]


def _ranks_by_comparisons(scores: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """The fair ranks as two comparisons and two counts (the form fair_ranks' signs replaced)."""
    s = scores.gather(1, target.view(-1, 1))
    return 1.0 + (scores > s).sum(1).to(torch.float64) + ((scores == s).sum(1).to(torch.float64) - 1.0) / 2.0


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64, torch.bfloat16])
def test_fair_ranks_from_signs_equal_the_comparisons_bit_for_bit(dtype: torch.dtype) -> None:
    """fair_ranks' sum of signs gives the ranks of the comparisons exactly: ties (many, coarse
    scores), -inf (filtered), +inf, subnormal gaps, a NaN (the fallback), rows of one score."""
    g = torch.Generator().manual_seed(3)
    for rows, n in ((384, 209), (7, 1), (5, 3000), (64, 2)):
        scores = (torch.randn(rows, n, generator=g) * 4).round().to(dtype)  # many ties
        target = torch.randint(0, n, (rows,), generator=g)
        if n > 2:
            scores[0, 1] = float("-inf")
            scores[1, :] = 0.0
            scores[2, 2] = float("inf")
            tiny = torch.finfo(dtype).tiny
            scores[3, :3] = torch.tensor([tiny / 4, tiny / 2, tiny / 4], dtype=dtype)  # subnormals
            target[3] = 0
        want = _ranks_by_comparisons(scores, target)
        got = fair_ranks(scores, target)
        assert got.dtype == torch.float64 and torch.equal(got, want)
        scores[-1, 0] = float("nan")  # a NaN anywhere: the comparisons (NaN is neither above nor equal)
        assert torch.equal(fair_ranks(scores, target), _ranks_by_comparisons(scores, target))


def _model() -> Analogy:
    # dim 1: one real float, so score(h, r, t) = e_h * r * e_t
    m = Analogy(5, 1, 1, reciprocal=False)
    with torch.no_grad():
        m.ent[:, 0] = torch.tensor([1.0, 2.0, 2.0, 3.0, 0.5])
        m.rel[0, 0] = 1.0
    return m


def test_filtered_ranks_known() -> None:
    m = _model()
    test = np.array([[0, 0, 1]])  # scores of (0, r, t) for t=0..4: 1, 2, 2, 3, 0.5
    # unfiltered: entity 3 beats it, entity 2 ties -> 1 + 1 + 0.5 = 2.5
    m_raw = evaluate(m, test, None, ["r"])
    assert m_raw.ranks_tail.tolist() == [2.5]
    # filtering (0, r, 3) as a known fact removes the better entity -> rank 1.5
    filt = FilterIndex(np.array([[0, 0, 1], [0, 0, 3]]))
    m_f = evaluate(m, test, filt, ["r"])
    assert m_f.ranks_tail.tolist() == [1.5]
    # head side: scores of (h, r, 1) = 2 * e_h: 2, 4, 4, 6, 1; target h=0 -> 3 above -> 4
    assert m_f.ranks_head.tolist() == [4.0]
    assert m_f.mrr == pytest.approx((1 / 1.5 + 1 / 4) / 2)
    assert m_f.per_relation["r"].n == 2
    totals = evaluate(m, test, filt, ["r"], per_relation=False)  # what early stopping reads
    assert totals.per_relation == {} and (totals.mrr, totals.hits10) == (m_f.mrr, m_f.hits10)


def test_candidates_restrict() -> None:
    m = _model()
    cand = {0: torch.tensor([True, True, False, False, False])}
    res = evaluate(m, np.array([[0, 0, 1]]), None, ["r"], candidates=cand)
    assert res.ranks_tail.tolist() == [1.0]


def test_all_equal_scores_rank_as_random() -> None:
    m = Analogy(5, 1, 4, reciprocal=False)
    with torch.no_grad():
        m.ent.zero_()
    res = evaluate(m, np.array([[0, 0, 1]]), None, ["r"])
    assert res.ranks_tail.tolist() == [3.0]  # middle of 5, not 1


def test_rank_summary_figures_are_numpy_means_bit_for_bit() -> None:
    """RankSummary.of skips np.mean's overhead; its figures are np.mean's, bit for bit, as floats."""
    from bt_robot.kge.evaluation import RankSummary

    rng = np.random.default_rng(0)
    for _ in range(300):
        ranks = rng.integers(1, 300, int(rng.integers(1, 500))).astype(np.float64) + 0.5 * rng.integers(0, 2)
        s = RankSummary.of(ranks)
        want = [np.mean(1.0 / ranks), np.mean(ranks), np.mean(ranks <= 1), np.mean(ranks <= 3), np.mean(ranks <= 10)]
        got = [s.mrr, s.mr, s.hits1, s.hits3, s.hits10]
        assert got == [float(x) for x in want] and all(type(x) is float for x in got) and s.n == ranks.size


def test_filter_index_finds_every_known_answer_of_each_query() -> None:
    """FilterIndex.known: each query's known answers, ascending, on both sides; a query with an id
    past every known one (or none known) gets none."""
    from bt_robot.kge.triples import Side

    rng = np.random.default_rng(3)
    trip = np.stack([rng.integers(0, 9, 80), rng.integers(0, 3, 80), rng.integers(0, 9, 80)], 1)
    filt = FilterIndex(trip)
    known = {tuple(x) for x in trip.tolist()}
    ents, rels = rng.integers(0, 12, 60), rng.integers(0, 5, 60)
    for side, first, second in ((Side.TAIL, ents, rels), (Side.HEAD, rels, ents)):
        rows, answers = filt.known(side, first, second)
        got = list(zip(rows.tolist(), answers.tolist()))
        want = [(i, x) for i in range(60) for x in range(9)
                if ((int(first[i]), int(second[i]), x) if side is Side.TAIL else (x, int(first[i]), int(second[i]))) in known]
        assert got == want and len(want) > 20


@pytest.mark.parametrize("name", ["analogy", "complex", "distmult", "rescal"])
@pytest.mark.parametrize("reciprocal", [True, False])
def test_valid_ranker_gives_evaluate_totals_bit_for_bit(name: str, reciprocal: bool) -> None:
    """ValidRanker (early stopping's ranking, its filter found once) gives evaluate()'s MRR and
    Hits@10 exactly, epoch after epoch: with and without a filter, with repeated triples, ties
    (entities with equal rows), answers the filter does not know, more triples than a batch."""
    from bt_robot.kge.evaluation import ValidRanker
    from bt_robot.kge.models import model_class

    g = torch.Generator().manual_seed(5)
    rng = np.random.default_rng(5)
    m = model_class(name)(40, 4, 8, reciprocal, 0.5, g)
    with torch.no_grad():
        m.ent[7] = m.ent[3]  # a tie with entity 3 in every query
        m.ent[11] = m.ent[3]
    known = np.stack([rng.integers(0, 40, 300), rng.integers(0, 4, 300), rng.integers(0, 40, 300)], 1)
    valid = np.concatenate([known[:400:3], known[:20], [[3, 1, 7], [39, 3, 0]]])  # repeats, a tie target
    big = np.concatenate([known, known[:250]])  # 550 triples: two of evaluate()'s batches of 512
    for triples, filt in ((valid, FilterIndex(np.concatenate([known, valid]))), (valid, FilterIndex(known[:50])),
                          (valid, None), (big, FilterIndex(known))):
        ranker = ValidRanker(triples, filt)
        for step in range(3):  # the model changes between epochs; the ranker's plan stays valid
            want = evaluate(m, triples, filt, ["a", "b", "c", "d"], per_relation=False)
            assert ranker.totals(m) == (want.mrr, want.hits10)
            with torch.no_grad():
                m.ent.add_(0.05 * torch.randn(m.ent.shape, generator=g))
                m.ent[7] = m.ent[3]
    assert 0 < want.mrr < 1


@pytest.mark.parametrize("name", ["analogy", "complex", "distmult", "rescal"])
def test_valid_ranker_at_thor_u_size_with_repeated_queries(name: str) -> None:
    """At THOR_U's size (209 entities, 200 floats, 192 triples whose (h, r) and (r, t) queries
    repeat: each side's distinct queries are scored once, but RESCAL's, whose grouped products
    depend on the row count) the totals are evaluate()'s exactly."""
    from bt_robot.kge.evaluation import ValidRanker
    from bt_robot.kge.models import model_class

    g = torch.Generator().manual_seed(8)
    rng = np.random.default_rng(8)
    m = model_class(name)(209, 15, 16 if name == "rescal" else 200, True, 0.3, g)
    known = np.stack([rng.integers(0, 209, 1600), rng.integers(0, 15, 1600), rng.integers(0, 209, 1600)], 1)
    hr = known[rng.integers(0, 1600, 192)]  # queries drawn from few pairs: repeats on both sides
    valid = np.stack([hr[:, 0] % 40, hr[:, 1] % 4, hr[:, 2]], 1)
    valid[::3, 2] = valid[::3, 2] % 30
    filt = FilterIndex(np.concatenate([known, valid]))
    ranker = ValidRanker(valid, filt)
    for _ in range(3):
        want = evaluate(m, valid, filt, [str(i) for i in range(15)], per_relation=False)
        assert ranker.totals(m) == (want.mrr, want.hits10)
        with torch.no_grad():
            m.ent.add_(0.05 * torch.randn(m.ent.shape, generator=g))
    plan = ranker._plan[0][2]
    if m.rank_rows_alone:
        assert all(side[2] is not None and side[0].shape[0] < 192 for side in plan)  # both sides deduplicated
    else:
        assert all(side[2] is None for side in plan)


def test_valid_ranker_follows_a_grown_entity_table() -> None:
    """A model with more entities than the ranker's plan was made for gets a new plan (its flat
    filter positions depend on the row width): the totals stay evaluate()'s."""
    from bt_robot.kge.evaluation import ValidRanker

    g = torch.Generator().manual_seed(1)
    m = Analogy(10, 2, 4, True, 0.5, g)
    valid = np.array([[0, 0, 1], [1, 1, 2], [2, 0, 3]])
    extra = [[h, r, x] for h, r, _ in valid.tolist() for x in range(4, 10)]  # many filtered answers per query
    filt = FilterIndex(np.concatenate([valid, extra]))
    ranker = ValidRanker(valid, filt)
    first = evaluate(m, valid, filt, ["a", "b"])
    assert ranker.totals(m) == (first.mrr, first.hits10)
    m.grow(25, 2, g)
    want = evaluate(m, valid, filt, ["a", "b"])
    assert ranker.totals(m) == (want.mrr, want.hits10) and want.mrr != first.mrr


def test_an_empty_filter_index_knows_no_answer() -> None:
    """FilterIndex of no triples: every query, on both sides, has no known answer (and ranks as unfiltered)."""
    from bt_robot.kge.triples import Side

    filt = FilterIndex(np.zeros((0, 3), dtype=np.int64))
    for side in Side:
        rows, answers = filt.known(side, np.array([0, 2]), np.array([1, 0]))
        assert rows.shape == (0,) and answers.shape == (0,)
    m = Analogy(5, 1, 4, True, 0.5, torch.Generator().manual_seed(0))
    test = np.array([[0, 0, 1], [2, 0, 3]])
    assert evaluate(m, test, filt, ["r"]).mrr == evaluate(m, test, None, ["r"]).mrr
