"""Load on the fleet's shared SPARQL server: writes/s and queries/s with p50/p99 latency against a
real ``oxigraph serve``, with 1, 4 and 16 simulated robots at once. Not a test: prints figures.

Each simulated robot is a process with its own ``KnowledgeBase`` on the server (the remote
backend, so it sends exactly the updates a robot sends: one guarded update per answer, with its
claims check; an observation's current-state read and write) and loops over one step: record
an observation, record an answer with the fact it produced (half of the facts are shared by
every robot, so guards and race repairs are exercised), then two of a robot's reads (where an
instance was last seen; the tails known for a head and relation). Each robot runs for
``--seconds``; the figures are totals over all robots, ratios against the 1-robot run of the
same invocation.

    .venv/bin/python bench/bench_fleet_load.py                      # 1, 4, 16 robots, 8 s each
    .venv/bin/python bench/bench_fleet_load.py --robots 1 4 --seconds 5 --json out.json
    .venv/bin/python bench/bench_fleet_load.py --plot-only docs/results/fleet/bench_fleet_load.json

With --json, the PNG (throughput and latency against the number of robots) is written beside it.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import statistics
import sys
import tempfile
import time
from datetime import datetime, timedelta, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

T0 = datetime(2026, 3, 1, 9, 0, tzinfo=timezone.utc)


def robot(url: str, index: int, start: float, seconds: float, queue) -> None:
    from bt_robot.kb import QA, Fact, KnowledgeBase, Observation
    from bt_robot.kb.store import RemoteBackend
    from bt_robot.ontology import default_ontology

    onto = default_ontology()
    objects = sorted(k for k in onto.entities if k.endswith(".o"))
    rooms = sorted(k for k in onto.entities if k.endswith(".r"))
    pairs = [(o, r) for o in objects for r in rooms]
    backend = RemoteBackend(url, None)
    kb = KnowledgeBase(backend, onto, url)
    writes: list[float] = []
    queries: list[float] = []
    while time.time() < start:
        time.sleep(0.001)
    end = time.monotonic() + seconds
    i = 0
    while time.monotonic() < end:
        when = T0 + timedelta(seconds=i)
        inst = f"r{index}_mug_{i % 20}"
        t = time.perf_counter()
        kb.record_observation(Observation(inst, "mug.o", f"r{index}_counter_{i % 5}", "countertop.l", f"r{index}_kitchen",
                                          "kitchen.r", "on", when, (1.0, 2.0, 0.9), "head_camera", 0.9, 1, f"d{i}"))
        writes.append(time.perf_counter() - t)
        # even steps: a fact every robot adds (the same sequence); odd: this robot's own
        h, tl = pairs[(i // 2) % len(pairs)] if i % 2 == 0 else pairs[(7919 * (index + 1) + i) % len(pairs)]
        qid = f"r{index}-{i}"
        t = time.perf_counter()
        kb.record_answer(QA(qid, f"Is the {h} in the {tl}?", "yes_no", when, "yes", when, f"person{index}", "confirmed",
                            1, h, "ObjInRoom", tl), Fact(h, "ObjInRoom", tl, "human-confirmed", 1, when, f"person{index}", qid))
        writes.append(time.perf_counter() - t)
        t = time.perf_counter()
        kb.last_seen(inst)
        queries.append(time.perf_counter() - t)
        t = time.perf_counter()
        kb.known_tails(h, "ObjInRoom")
        queries.append(time.perf_counter() - t)
        i += 1
    queue.put({"writes": writes, "queries": queries, "repairs": backend.writer.stats.repairs})
    kb.close()


def pct(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def run(url: str, n: int, seconds: float) -> dict:
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    start = time.time() + 4.0 + 0.15 * n  # every robot imported and connected before the clock starts
    procs = [ctx.Process(target=robot, args=(url, i, start, seconds, queue)) for i in range(n)]
    for p in procs:
        p.start()
    results = [queue.get(timeout=seconds + 300) for _ in procs]
    for p in procs:
        p.join(timeout=60)
    writes = [x for r in results for x in r["writes"]]
    queries = [x for r in results for x in r["queries"]]
    return {"robots": n, "seconds": seconds, "writes": len(writes), "queries": len(queries),
            "writes_per_s": len(writes) / seconds, "queries_per_s": len(queries) / seconds,
            "write_p50_ms": 1000 * statistics.median(writes), "write_p99_ms": 1000 * pct(writes, 0.99),
            "query_p50_ms": 1000 * statistics.median(queries), "query_p99_ms": 1000 * pct(queries, 0.99),
            "repairs": sum(r["repairs"] for r in results)}


def plot(rows: list[dict], path: Path) -> Path:
    from bt_robot.plotting import pyplot, save_figure

    plt = pyplot()
    n = [r["robots"] for r in rows]
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6))
    a.plot(n, [r["writes_per_s"] for r in rows], "o-", label="writes/s")
    a.plot(n, [r["queries_per_s"] for r in rows], "s--", label="queries/s")
    a.set_xscale("log", base=2)
    a.set_xticks(n, [str(k) for k in n])
    a.set_xlabel("simulated robots")
    a.set_ylabel("operations per second (all robots)")
    a.legend()
    for key, style, label in (("write_p50_ms", "o-", "write p50"), ("write_p99_ms", "o:", "write p99"),
                              ("query_p50_ms", "s-", "query p50"), ("query_p99_ms", "s:", "query p99")):
        b.plot(n, [r[key] for r in rows], style, label=label)
    b.set_xscale("log", base=2)
    b.set_yscale("log")
    b.set_xticks(n, [str(k) for k in n])
    b.set_xlabel("simulated robots")
    b.set_ylabel("latency per robot operation (ms)")
    b.legend(fontsize=8)
    fig.suptitle("oxigraph serve shared by simulated robots (bench/bench_fleet_load.py)", fontsize=10)
    return save_figure(fig, path)


def main() -> None:
    from bt_robot.fleet.server import OxigraphServer

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, nargs="+", default=[1, 4, 16])
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--json", type=Path, help="also write the figures here (and the plot beside, as .png)")
    ap.add_argument("--plot-only", type=Path, metavar="JSON", help="only draw the plot of a --json file")
    args = ap.parse_args()
    if args.plot_only:
        print("wrote", plot(json.loads(args.plot_only.read_text()), args.plot_only.with_suffix(".png")))
        return
    import os
    from importlib.metadata import version

    print(f"oxigraph serve {version('oxigraph')} on 127.0.0.1; {os.cpu_count()} cores; {args.seconds:g} s per run; "
          "a robot's step: observation write + answer write + 2 reads")
    rows = []
    for n in args.robots:
        with tempfile.TemporaryDirectory() as tmp:
            srv = OxigraphServer(Path(tmp) / "oxigraph").start()
            try:
                rows.append(run(srv.url, n, args.seconds))
            finally:
                srv.stop()
    base = rows[0]
    print(f"{'robots':>6} {'writes/s':>9} {'x':>5} {'w p50 ms':>9} {'w p99 ms':>9} {'queries/s':>10} {'x':>5} "
          f"{'q p50 ms':>9} {'q p99 ms':>9} {'p99 w x':>8} {'repairs':>8}")
    for r in rows:
        print(f"{r['robots']:>6} {r['writes_per_s']:>9.1f} {r['writes_per_s'] / base['writes_per_s']:>5.2f} "
              f"{r['write_p50_ms']:>9.2f} {r['write_p99_ms']:>9.2f} {r['queries_per_s']:>10.1f} "
              f"{r['queries_per_s'] / base['queries_per_s']:>5.2f} {r['query_p50_ms']:>9.2f} {r['query_p99_ms']:>9.2f} "
              f"{r['write_p99_ms'] / base['write_p99_ms']:>8.2f} {r['repairs']:>8}")
    print(f"(x: against the {base['robots']}-robot run above, same invocation; p99 w x: write p99 against it)")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
        print("wrote", args.json, plot(rows, args.json.with_suffix(".png")))


if __name__ == "__main__":
    main()
