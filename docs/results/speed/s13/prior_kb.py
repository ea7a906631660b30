import time, shutil, os, json, statistics
from pathlib import Path
from bt_robot.kb import KnowledgeBase
from bt_robot.ontology import default_ontology
rows = [json.loads(l) for l in open("/work/baseline/run/facts.jsonl")]
prior = [(r["head"], r["relation"], r["tail"]) for r in rows if r["source"] == "prior"]
base = Path("/tmp/speed13/tpl2"); shutil.rmtree(base, ignore_errors=True); base.mkdir()
kb = KnowledgeBase.open(base / "src" / "kb", default_ontology()); kb.add_prior(prior); kb.snapshot(base / "snap"); kb.close()
res = {"add_prior": [], "template": []}
for i in range(6):
    t = time.perf_counter()
    kb = KnowledgeBase.open(base / f"a{i}" / "kb", default_ontology()); kb.add_prior(prior)
    kb.count_facts(source="prior"); kb.fact_rows(); kb.close()
    res["add_prior"].append(time.perf_counter() - t)
    t = time.perf_counter()
    (base / f"b{i}" / "kb").mkdir(parents=True); shutil.copytree(base / "snap", base / f"b{i}" / ".tmp")
    os.rename(base / f"b{i}" / ".tmp", base / f"b{i}" / "kb" / "oxigraph")
    kb = KnowledgeBase.open(base / f"b{i}" / "kb", default_ontology())
    kb.count_facts(source="prior"); kb.fact_rows(); kb.close()
    res["template"].append(time.perf_counter() - t)
for k, v in res.items(): print(k, f"min {min(v)*1e3:.0f} median {statistics.median(v)*1e3:.0f} max {max(v)*1e3:.0f} ms")
