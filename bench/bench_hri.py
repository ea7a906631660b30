"""Benchmark of the human-robot interaction: how fast and how well answers are understood, and
how fast questions are answered. Not a test: prints figures and ratios against peers measured in
the same run.

    .venv/bin/python bench/bench_hri.py              # 5000 simulated answers, 2000 questions
    .venv/bin/python bench/bench_hri.py --answers 20000 --typo-rate 0.2

Figures:
* parse_answer latency (cold: name caches cleared before every call; warm), against a naive peer
  (difflib.get_close_matches of the whole answer over every name of the range kind, no
  yes/no/don't-know handling) on the same answers;
* agreement of parse_answer with what the simulated person meant (and the peer's), with typos;
* parse_question latency, and Reasoner.answer latency on an in-memory KB against the KB query it
  wraps (kb.last_seen), i.e. the reasoner's overhead.
"""

from __future__ import annotations

import argparse
import difflib
import gc
import random
import statistics
import sys
import time
from datetime import datetime, timedelta, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_robot.hri import HouseholdTruth, SimulatedHuman, make_open, make_yes_no, parse_answer  # noqa: E402
from bt_robot.language import matching  # noqa: E402
from bt_robot.ontology import default_ontology, normalise  # noqa: E402


def _pct(xs: list[float], p: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(p * len(xs)))]


def naive_parse(text: str, question, ontology) -> tuple[str, str | None]:
    """The peer: the closest name of the range kind to the whole answer, else 'unparsed'."""
    kind = ontology.relation(question.relation).range
    names = ontology.names(kind)
    hit = difflib.get_close_matches(normalise(text), list(names), n=1, cutoff=0.6)
    return ("entity", names[hit[0]][0]) if hit else ("unparsed", None)


def bench_answers(n: int, typo_rate: float, seed: int) -> None:
    ont = default_ontology()
    truth = HouseholdTruth.household()
    human = SimulatedHuman(truth, ont, seed=seed, delay=(0, 0), dont_know_rate=0.1, error_rate=0.1,
                           typo_rate=typo_rate)
    rng = random.Random(seed)
    keys = sorted(truth.tails_of)
    cases = []
    for _ in range(n):
        head, rel = rng.choice(keys)
        cands = sorted(e.key for e in ont.entities_of_kind(ont.relation(rel).range))
        q = make_yes_no(head, rel, rng.choice(cands), ont) if rng.random() < 0.5 else make_open(head, rel, ont)
        human.ask(q, 0)
        cases.append((q, human.poll(0), human.log[-1]))
    print(f"{n} simulated answers ({len({c[1] for c in cases})} distinct texts), typo rate {typo_rate}")

    cold, warm, agree, loose = [], [], 0, 0
    for q, text, meant in cases:
        matching._CACHE.clear()
        t = time.perf_counter()
        got = parse_answer(text, q, ont)
        cold.append((time.perf_counter() - t) * 1e3)
        t = time.perf_counter()
        parse_answer(text, q, ont)
        warm.append((time.perf_counter() - t) * 1e3)
        if (got.kind, got.entity) == (meant.meant, meant.entity):
            agree += 1
            loose += not got.sure
    # cold includes rebuilding the name index; measure it apart
    matching._CACHE.clear()
    t = time.perf_counter()
    matching.name_index(ont, ont.kind("r"))
    build_ms = (time.perf_counter() - t) * 1e3

    peer_ms, peer_agree = [], 0
    for q, text, meant in cases:
        t = time.perf_counter()
        kind, ent = naive_parse(text, q, ont)
        peer_ms.append((time.perf_counter() - t) * 1e3)
        peer_agree += (kind, ent) == (meant.meant, meant.entity)
    warm_med, peer_med = statistics.median(warm), statistics.median(peer_ms)
    print(f"  parse_answer warm: median {warm_med:.3f} ms, p99 {_pct(warm, 0.99):.3f} ms, max {max(warm):.3f} ms")
    print(f"  parse_answer cold (index rebuilt each call, {build_ms:.2f} ms of it): median "
          f"{statistics.median(cold):.3f} ms, p99 {_pct(cold, 0.99):.3f} ms")
    print(f"  naive peer (difflib over all names): median {peer_med:.3f} ms, p99 {_pct(peer_ms, 0.99):.3f} ms")
    print(f"  speed ratio peer / parse_answer (warm medians): {peer_med / warm_med:.1f}x")
    print(f"  agreement with what the person meant: parse_answer {agree / n:.1%} "
          f"({loose} of them loose matches that the robot checks back), naive peer {peer_agree / n:.1%}")


def sweep_typos(n: int, seed: int, out: Path) -> None:
    """Agreement and check-back share against the typo rate; a PNG in ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ont = default_ontology()
    truth = HouseholdTruth.household()
    rates = [0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0]
    agree, checks, peer = [], [], []
    keys = sorted(truth.tails_of)
    for rate in rates:
        human = SimulatedHuman(truth, ont, seed=seed, delay=(0, 0), typo_rate=rate)
        rng = random.Random(seed)
        a = c = p = 0
        for _ in range(n):
            head, rel = rng.choice(keys)
            q = make_open(head, rel, ont)
            human.ask(q, 0)
            text, meant = human.poll(0), human.log[-1]
            got = parse_answer(text, q, ont)
            ok = (got.kind, got.entity) == (meant.meant, meant.entity)
            a += ok
            c += ok and not got.sure
            p += naive_parse(text, q, ont) == (meant.meant, meant.entity)
        agree.append(a / n)
        checks.append(c / n)
        peer.append(p / n)
        print(f"  typo rate {rate:.1f}: understood {a / n:.1%} (of which checked back {c / n:.1%}), naive peer {p / n:.1%}")
    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.plot(rates, agree, "o-", label="parse_answer: right entity")
    ax.plot(rates, checks, "s--", label="... after a check-back (loose match)")
    ax.plot(rates, peer, "^:", label="naive peer (difflib over names)")
    ax.set_xlabel("typo rate (a one-word name of 6+ letters loses a letter)")
    ax.set_ylabel(f"share of {n} open answers")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="center left")
    ax.set_title("Understanding simulated answers to open questions")
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "parse_vs_typos.png", dpi=120)
    print(f"  wrote {out / 'parse_vs_typos.png'}")


def bench_questions(n: int, seed: int) -> None:
    from bt_robot.kb import KnowledgeBase, Observation
    from bt_robot.kb.io import read_tsv
    from bt_robot.reasoner import Reasoner, parse_question

    ont = default_ontology()
    now = datetime(2026, 12, 13, 12, 0, tzinfo=timezone.utc)
    rng = random.Random(seed)
    kb = KnowledgeBase.open(":memory:", ont)
    kb.begin_session(1)
    objs = [e.key for e in ont.entities_of_kind("o")][:40]
    locs = ["countertop.l", "diningtable.l", "sofa.l", "shelf.l", "desk.l", "bed.l"]
    rooms = ["kitchen.r", "living_room.r", "bedroom.r", "bathroom.r"]
    obs = []
    for i in range(200):
        cls = rng.choice(objs)
        loc, room = rng.choice(locs), rng.choice(rooms)
        obs.append(Observation(f"{cls[:-2]}_{i}", cls, f"{loc[:-2]}_1", loc, f"{room[:-2]}_1", room, "on",
                               now - timedelta(minutes=rng.randint(1, 3000)), (0.0, 0.0, 0.9)))
    kb.record_observations(obs)
    triples = [t for _, t in read_tsv(ROOT / "data/thor_u/train.tsv")]
    kb.add_prior(triples)
    forms = ["where is the {o}?", "where are {o}s usually?", "what is a {o} made of?", "what can a {o} be used for?",
             "which {o}s did you see in the kitchen today?", "what is on the countertop?", "hello there"]
    texts = [rng.choice(forms).replace("{o}", ont.label(rng.choice(objs))) for _ in range(n)]
    t = time.perf_counter()
    for text in texts:
        parse_question(text, ont)
    pq = (time.perf_counter() - t) / n * 1e3
    r = Reasoner(kb, None, ont, now=lambda: now)
    where = [f"where is the {ont.label(o)}?" for o in objs]
    lat, peer = [], []
    for i in range(min(n, 300)):
        o = objs[i % len(objs)]
        t = time.perf_counter()
        r.answer(where[i % len(where)])
        lat.append((time.perf_counter() - t) * 1e3)
        t = time.perf_counter()
        kb.last_seen(o)
        peer.append((time.perf_counter() - t) * 1e3)
    print(f"{n} questions: parse_question mean {pq:.3f} ms")
    print(f"  Reasoner.answer('where is the X?') on an in-memory KB (200 sightings, {len(triples)} facts): "
          f"median {statistics.median(lat):.2f} ms; the kb.last_seen query alone: median "
          f"{statistics.median(peer):.2f} ms; ratio {statistics.median(lat) / statistics.median(peer):.2f}x")
    kb.close()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--answers", type=int, default=5000)
    ap.add_argument("--questions", type=int, default=2000)
    ap.add_argument("--typo-rate", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sweep", type=int, default=1000, help="answers per typo rate in the sweep (0: skip it)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs/results/hri", help="where the PNG goes")
    a = ap.parse_args()
    gc.disable()  # collector pauses are not the parser's cost; the machine's load still shows in p99
    bench_answers(a.answers, a.typo_rate, a.seed)
    if a.sweep:
        print(f"typo sweep, {a.sweep} open answers per rate:")
        sweep_typos(a.sweep, a.seed, a.out)
    bench_questions(a.questions, a.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
