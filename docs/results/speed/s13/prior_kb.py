"""A new KB and its prior graph three ways, 5 of each in turn: add_prior as main writes it; the
store copied from a backup kept after that write (tried first, not kept); the N-Quads text of that
store loaded in one transaction (bt_robot.prior_kb_cache). Then the same reads on each: 3 x the
prior's heads through known_tails_of, and every fact row read 5 times. The same quads each way."""
import time, shutil, json, statistics
from pathlib import Path
import pyoxigraph as ox
from bt_robot.kb import KnowledgeBase
from bt_robot.ontology import default_ontology
rows = [json.loads(l) for l in open("/work/baseline/run/facts.jsonl")]
prior = [(r["head"], r["relation"], r["tail"]) for r in rows if r["source"] == "prior"]
heads = sorted({h for h, _, _ in prior})
base = Path("/tmp/speed13/pkb"); shutil.rmtree(base, ignore_errors=True); base.mkdir()
kb = KnowledgeBase.open(base / "src" / "kb", default_ontology()); kb.add_prior(prior)
kb.snapshot(base / "snap"); nq = kb.dump_nquads(); ref = sorted(str(q) for q in kb._backend.ox); kb.close()
onto = default_ontology(); rels = sorted(onto.relations)
def reads(kb):
    t = time.perf_counter()
    for _ in range(3):
        for h in heads:
            kb.known_tails_of(h, [r for r in rels if onto.relation(r).domain == onto.kind_of(h)])
    t1 = time.perf_counter()
    for _ in range(5):
        kb._read_fact_rows()
    return t1 - t, time.perf_counter() - t1
def written(d):
    kb = KnowledgeBase.open(d, default_ontology()); kb.add_prior(prior); return kb
def copied(d):
    d.mkdir(parents=True); shutil.copytree(base / "snap", d / "oxigraph"); return KnowledgeBase.open(d, default_ontology())
def loaded(d):
    kb = KnowledgeBase.open(d, default_ontology()); kb.load_nquads(nq); return kb
ways = {"add_prior (main)": written, "store copied (tried)": copied, "N-Quads loaded (kept)": loaded}
res = {k: [] for k in ways}
for i in range(5):
    for k, f in ways.items():
        t = time.perf_counter(); kb = f(base / f"{i}-{len(res[k])}-{k[:4]}" / "kb"); kb.count_facts(source="prior"); made = time.perf_counter() - t
        a, b = reads(kb); assert sorted(str(q) for q in kb._backend.ox) == ref; kb.close()
        res[k].append((made, a, b))
for k, v in res.items():
    m = [x[0] for x in v]; a = [x[1] for x in v]; b = [x[2] for x in v]
    print(f"{k:22s} made {1e3*statistics.median(m):5.0f} ms ({1e3*min(m):.0f}-{1e3*max(m):.0f}); then {3*len(heads)} known_tails_of "
          f"{1e3*statistics.median(a):5.1f} ms ({1e3*min(a):.1f}-{1e3*max(a):.1f}), 5 reads of every fact row {1e3*statistics.median(b):5.1f} ms ({1e3*min(b):.1f}-{1e3*max(b):.1f})")
