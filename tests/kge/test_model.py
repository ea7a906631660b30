"""The ANALOGY score function: hand-computed value, both query forms, AutoSF cross-check."""

from __future__ import annotations

import pytest
import torch

from bt_robot.kge.models.analogy import Analogy, split_dim


def test_split_dim_any_size() -> None:
    assert split_dim(8) == (4, 2)
    assert split_dim(7) == (5, 1)
    assert split_dim(2) == (2, 0)
    for d in range(1, 30):
        a, c = split_dim(d)
        assert a + 2 * c == d


def test_score_hand_computed() -> None:
    m = Analogy(2, 1, 4, reciprocal=False)  # 2 real floats, 1 complex number
    with torch.no_grad():
        m.ent[0] = torch.tensor([1.0, 2.0, 3.0, 4.0])   # real (1, 2), complex 3 + 4i
        m.ent[1] = torch.tensor([5.0, -1.0, 2.0, -3.0])  # real (5, -1), complex 2 - 3i
        m.rel[0] = torch.tensor([0.5, 2.0, 1.0, 2.0])   # real (0.5, 2), complex 1 + 2i
    # real part: 1*0.5*5 + 2*2*(-1) = 2.5 - 4 = -1.5
    # complex: Re((3+4i)(1+2i) conj(2-3i)) = Re((-5+10i)(2+3i)) = -10 - 30 = -40
    s = m.score_hrt(torch.tensor([0]), torch.tensor([0]), torch.tensor([1]))
    assert float(s.detach()) == pytest.approx(-41.5)


def test_tail_and_head_queries_agree() -> None:
    g = torch.Generator().manual_seed(0)
    m = Analogy(6, 2, 10, reciprocal=False, generator=g)
    h, r = torch.tensor([1, 4]), torch.tensor([0, 1])
    t = torch.tensor([2, 3])
    with torch.no_grad():
        tails = m.score_tails(h, r)
        heads = m.score_heads(t, r)
        direct = [(float(m.score_hrt(h[i:i + 1], r[i:i + 1], torch.tensor([3]))),
                   float(m.score_hrt(torch.tensor([5]), r[i:i + 1], t[i:i + 1]))) for i in range(2)]
    for i in range(2):
        assert float(tails[i, 3]) == pytest.approx(direct[i][0], rel=1e-5)
        assert float(heads[i, 5]) == pytest.approx(direct[i][1], rel=1e-5)


def test_not_symmetric_in_complex_part() -> None:
    g = torch.Generator().manual_seed(1)
    m = Analogy(2, 1, 8, reciprocal=False, generator=g)
    with torch.no_grad():
        a = float(m.score_hrt(torch.tensor([0]), torch.tensor([0]), torch.tensor([1])))
        b = float(m.score_hrt(torch.tensor([1]), torch.tensor([0]), torch.tensor([0])))
    assert a != pytest.approx(b)


def test_matches_pykeen_autosf() -> None:
    modules = pytest.importorskip("pykeen.nn.modules")
    coefficients = [(0, 0, 0, 1), (1, 1, 1, 1), (2, 2, 2, 1), (2, 3, 3, 1), (3, 2, 3, 1), (3, 3, 2, -1)]
    inter = modules.AutoSFInteraction(coefficients=coefficients)
    g = torch.Generator().manual_seed(3)
    m = Analogy(7, 3, 12, reciprocal=False, generator=g)
    h, r, t = torch.tensor([0, 1, 2, 6]), torch.tensor([0, 1, 2, 1]), torch.tensor([3, 4, 5, 0])
    ours = m.score_hrt(h, r, t)
    theirs = inter(h=tuple(m.ent[h].detach().chunk(4, -1)), r=tuple(m.rel[r].detach().chunk(4, -1)),
                   t=tuple(m.ent[t].detach().chunk(4, -1)))
    assert torch.allclose(ours.detach(), theirs, atol=1e-5)
