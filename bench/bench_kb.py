"""Benchmark of the knowledge base: bulk-insert rate and median latency of the experience
queries, for our KB (Oxigraph on disk through oxrdflib) and rdflib's default in-memory store,
in the same run, at 10k / 100k / 1M observation triples. Not a test: prints figures and ratios.

    .venv/bin/python bench/bench_kb.py                 # 10k, 100k, 1M (memory store up to --memory-max)
    .venv/bin/python bench/bench_kb.py --sizes 10000 100000 --reps 30

Writes a PNG of the latencies next to docs/kb.md (docs/results/kb/bench_kb.png).
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import tempfile
import time
from datetime import datetime, timedelta, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_robot.kb import Fact, KnowledgeBase, Observation  # noqa: E402

T0 = datetime(2026, 1, 1, tzinfo=timezone.utc)
CLASSES = ["mug.o", "apple.o", "book.o", "cup.o", "bowl.o", "remotecontrol.o", "cellphone.o", "pen.o", "plate.o",
           "pillow.o"]
LOCATIONS = [("countertop", "countertop.l"), ("diningtable", "diningtable.l"), ("sofa", "sofa.l"),
             ("shelf", "shelf.l"), ("desk", "desk.l"), ("bed", "bed.l"), ("sinkbasin", "sinkbasin.l"),
             ("coffeetable", "coffeetable.l")]
ROOMS = [("kitchen_1", "kitchen.r"), ("living_room_1", "living_room.r"), ("bedroom_1", "bedroom.r"),
         ("bathroom_1", "bathroom.r")]
N_INSTANCES = 300
N_LOCATIONS = 48
SPAN = timedelta(days=30)


def world(rng: random.Random):
    """Instances of classes, location instances in rooms."""
    instances = [(f"{CLASSES[i % len(CLASSES)].split('.')[0]}_{i}", CLASSES[i % len(CLASSES)]) for i in range(N_INSTANCES)]
    locations = []
    for j in range(N_LOCATIONS):
        stem, cls = LOCATIONS[j % len(LOCATIONS)]
        room, rcls = ROOMS[j % len(ROOMS)]
        locations.append((f"{stem}_{j}", cls, room, rcls))
    return instances, locations


def observations(n: int, rng: random.Random, instances, locations) -> list[Observation]:
    step = SPAN / n
    out = []
    for k in range(n):
        inst, cls = rng.choice(instances)
        loc, lcls, room, rcls = rng.choice(locations)
        out.append(Observation(inst, cls, loc, lcls, room, rcls, "on", T0 + step * k,
                               (rng.uniform(0, 10), rng.uniform(0, 10), 0.8), "head_camera",
                               round(rng.uniform(0.5, 1.0), 3), 1 + (k * 4) // n, f"d{k}"))
    return out


def triples_per_observation(sample: Observation) -> int:
    """The history triples the KB writes for one observation (about the observation node itself;
    the 4 class / room triples about its instance, location and room are shared by all)."""
    with KnowledgeBase.open(":memory:") as kb:
        iri, history, _current, _inst, _t = kb._observation_quads(sample)
    return sum(1 for s, _p, _o, _g in history if s == iri)


def load(kb: KnowledgeBase, obs: list[Observation], batch: int = 2000) -> float:
    t = time.perf_counter()
    for i in range(0, len(obs), batch):
        kb.record_observations(obs[i:i + batch])
    return time.perf_counter() - t


def median_ms(fn, args_list) -> float:
    times = []
    for args in args_list:
        t = time.perf_counter()
        fn(*args)
        times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times)


def queries(kb: KnowledgeBase, rng: random.Random, instances, locations, reps: int) -> dict[str, float]:
    def window():
        start = T0 + SPAN * rng.random() * 0.95
        return start, start + timedelta(hours=6)

    seen = sorted({s.instance for s in kb.instances()})
    inst = [(rng.choice(seen),) for _ in range(reps)]
    cls = [(rng.choice(CLASSES),) for _ in range(reps)]
    loc = [(rng.choice(locations)[0],) for _ in range(reps)]
    room_w = [(rng.choice(ROOMS)[0], *window()) for _ in range(reps)]
    room_week = []
    for _ in range(reps):
        start = T0 + SPAN * rng.random() * 0.7
        room_week.append((rng.choice(ROOMS)[0], start, start + timedelta(days=7)))
    loc_w = [(rng.choice(locations)[0], *window()) for _ in range(reps)]
    return {
        "last_seen(instance)": median_ms(kb.last_seen, inst),
        "last_seen(class)": median_ms(kb.last_seen, cls),
        "on_now(location)": median_ms(kb.on_now, loc),
        "seen_in_room(room, 6 h)": median_ms(kb.seen_in_room, room_w),
        "seen_on(location, 6 h)": median_ms(kb.seen_on, loc_w),
        "seen_in_room(room, 7 days)": median_ms(kb.seen_in_room, room_week),
        "history(instance)": median_ms(kb.history, inst),
        "confirmed_in_session(1)": median_ms(kb.confirmed_in_session, [(1,)] * reps),
        "facts_per_session()": median_ms(lambda: kb.facts_per_session(), [()] * reps),
    }


def facts(kb: KnowledgeBase) -> None:
    kb.begin_session(1)
    for i, c in enumerate(CLASSES):
        kb.add_fact(Fact(c, "ObjInRoom", ROOMS[i % len(ROOMS)][1], "human-confirmed", time=T0, person="Anna"))


def single_writes(n: int) -> dict[str, float]:
    """Median latency (ms) of ``n`` single ``add_fact`` and ``n`` single ``record_observation``
    calls into a fresh KB on disk (each one atomic write)."""
    rng = random.Random(2)
    instances, locations = world(rng)
    obs = observations(n, rng, instances, locations)
    heads = [f"thing{i}.o" for i in range(n)]
    with tempfile.TemporaryDirectory() as tmp, KnowledgeBase.open(Path(tmp) / "kb") as kb:
        kb.begin_session(1)
        return {
            "add_fact": median_ms(kb.add_fact, [(Fact(h, "ObjInRoom", "kitchen.r", "human-confirmed", time=T0),)
                                                for h in heads]),
            "record_observation": median_ms(kb.record_observation, [(o,) for o in obs]),
        }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000], help="observation triples")
    ap.add_argument("--reps", type=int, default=50, help="query repetitions (median)")
    ap.add_argument("--memory-max", type=int, default=1_000_000, help="largest size also run on rdflib's memory store")
    ap.add_argument("--single-writes", type=int, default=300, help="single writes of each kind timed (0: none)")
    ap.add_argument("--png", type=Path, default=ROOT / "docs" / "results" / "kb" / "bench_kb.png")
    args = ap.parse_args()

    rng = random.Random(0)
    instances, locations = world(rng)
    results: dict[tuple[str, int], dict] = {}
    per_obs = triples_per_observation(observations(1, random.Random(0), instances, locations)[0])
    print(f"{per_obs} history triples per observation", flush=True)
    for size in args.sizes:
        n_obs = size // per_obs
        obs = observations(n_obs, random.Random(size), instances, locations)
        for store in ("oxigraph", "memory"):
            if store == "memory" and size > args.memory_max:
                print(f"[{size:>9,} triples] rdflib memory store: skipped (--memory-max {args.memory_max:,})", flush=True)
                continue
            with tempfile.TemporaryDirectory() as tmp:
                location = Path(tmp) / "kb" if store == "oxigraph" else ":memory:"
                with KnowledgeBase.open(location) as kb:
                    facts(kb)
                    secs = load(kb, obs)
                    rate = n_obs * per_obs / secs
                    print(f"[{size:>9,} triples] {store:8s} bulk insert {n_obs:,} observations in {secs:6.2f} s: "
                          f"{rate:,.0f} triples/s", flush=True)
                    reps = args.reps if (store == "oxigraph" or size <= 100_000) else max(5, args.reps // 10)
                    used = {o.location for o in obs}  # a small KB has not seen every location: ask about seen ones
                    lat = queries(kb, random.Random(1), instances, [loc for loc in locations if loc[0] in used], reps)
                    for name, ms in lat.items():
                        print(f"[{size:>9,} triples] {store:8s} {name:28s} median {ms:9.3f} ms  ({reps} runs)", flush=True)
                    results[(store, size)] = {"rate": rate, "lat": lat, "reps": reps}
    report(results, args.sizes)
    plot(results, args.sizes, args.png)
    if args.single_writes:
        for name, ms in single_writes(args.single_writes).items():
            print(f"single {name}: median {ms:.2f} ms ({args.single_writes} writes into a fresh KB)")


def report(results: dict, sizes: list[int]) -> None:
    print("\n## Summary (median latency in ms; ratio = memory / Oxigraph latency, Oxigraph / memory rate)\n")
    names = list(next(iter(results.values()))["lat"])
    head = "| query | " + " | ".join(f"{s // 1000}k Oxigraph | {s // 1000}k memory | ratio" for s in sizes) + " |"
    print(head)
    print("|" + "---|" * (1 + 3 * len(sizes)))
    for name in ["bulk insert (triples/s)"] + names:
        cells = []
        for s in sizes:
            ox, mem = results.get(("oxigraph", s)), results.get(("memory", s))
            if name.startswith("bulk"):
                a = ox["rate"] if ox else None
                b = mem["rate"] if mem else None
                fmt = lambda v: f"{v:,.0f}" if v is not None else "-"  # noqa: E731
            else:
                a = ox["lat"][name] if ox else None
                b = mem["lat"][name] if mem else None
                fmt = lambda v: f"{v:.2f}" if v is not None else "-"  # noqa: E731
            # above 1: ours is faster (a rate is higher, a latency lower)
            ratio = ("-" if not (a and b) else f"{a / b:.1f}x" if name.startswith("bulk") else f"{b / a:.1f}x")
            cells.append(f"{fmt(a)} | {fmt(b)} | {ratio}")
        print(f"| {name} | " + " | ".join(cells) + " |")


def plot(results: dict, sizes: list[int], png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(next(iter(results.values()))["lat"])
    fig, axes = plt.subplots(1, len(sizes), figsize=(5 * len(sizes), 4.5), sharey=True)
    axes = [axes] if len(sizes) == 1 else axes
    for ax, s in zip(axes, sizes):
        for k, store in enumerate(("oxigraph", "memory")):
            r = results.get((store, s))
            if not r:
                continue
            ax.barh([i + 0.4 * k for i in range(len(names))], [r["lat"][n] for n in names], height=0.4,
                    label="Oxigraph (ours)" if store == "oxigraph" else "rdflib memory")
        ax.set_xscale("log")
        ax.set_title(f"{s:,} observation triples")
        ax.set_xlabel("median latency (ms, log)")
        ax.axvline(10, color="grey", lw=0.8, ls="--")
    axes[0].set_yticks([i + 0.2 for i in range(len(names))], names)
    axes[0].legend(loc="lower right")
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    print(f"\nplot: {png}")


if __name__ == "__main__":
    main()
