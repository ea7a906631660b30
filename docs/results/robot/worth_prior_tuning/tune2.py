"""tune.py VARIANTS.json LO HI RUNS JOBS [SESSIONS]: gain runs; prints per variant questions, new facts,
facts/question, don't-know share, final home MRR (mean ± 95% t over seeds)."""
import json, subprocess, sys, os, statistics as st
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
raw = json.loads(Path(sys.argv[1]).read_text())
variants = {k: (v if isinstance(v, str) else v["toml"]) for k, v in raw.items()}
ENVS = {k: v.get("env", {}) for k, v in raw.items() if not isinstance(v, str)}
lo, hi, runs, jobs = int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4]), int(sys.argv[5])
sessions = sys.argv[6] if len(sys.argv) > 6 else "6"
py = "/work/main/.venv/bin/python"
def one(name, toml, seed):
    d = runs / f"{name}_s{seed}"
    if not (d / "done").exists():
        subprocess.run(["rm", "-rf", str(d)]); d.parent.mkdir(parents=True, exist_ok=True)
        cfg = runs / f"{name}.toml"; cfg.write_text(toml)
        with open(str(d) + ".log", "w") as log:
            env = dict(os.environ, **ENVS.get(name, {}))
            rc = subprocess.run([py, "-m", "bt_robot.cli", "run", "--no-render", "--seed", str(seed), "--sessions", sessions,
                                 "--config", str(cfg), "--run-dir", str(d)], stdout=log, stderr=subprocess.STDOUT, env=env).returncode
        (d / "done").write_text(str(rc))
    return d
with ThreadPoolExecutor(jobs) as ex:
    list(ex.map(lambda a: one(*a), [(n, t, s) for n, t in variants.items() for s in range(lo, hi + 1)]))
from scipy import stats
def ci(xs):
    m = st.mean(xs); h = stats.t.ppf(0.975, len(xs)-1) * st.stdev(xs) / len(xs) ** 0.5 if len(xs) > 1 else 0
    return f"{m:.3f}±{h:.3f}"
for name in variants:
    q, new, fq, idk, fin, rc = [], [], [], [], [], []
    for s in range(lo, hi + 1):
        d = runs / f"{name}_s{s}"
        rows = [json.loads(l) for l in (d / "qa.jsonl").read_text().splitlines()]
        facts = [json.loads(l) for l in (d / "facts.jsonl").read_text().splitlines()]
        n = sum(1 for f in facts if f.get("new"))
        recs = [json.loads(l) for l in (d / "sessions.jsonl").read_text().splitlines()]
        q.append(len(rows)); new.append(n); fq.append(n / max(len(rows), 1))
        idk.append(sum(r["outcome"] == "unknown" for r in rows) / max(len(rows), 1))
        fin.append(recs[-1]["home_exam"]["mrr"]); rc.append((d / "done").read_text())
    print(f"{name:14s} q {ci(q)} new {ci(new)} f/q {ci(fq)} idk {ci(idk)} final {ci(fin)} rc {set(rc)}")
base = os.environ.get("BASE")
if base:
    def per(name, key):
        out = []
        for s in range(lo, hi + 1):
            d = runs / f"{name}_s{s}"
            rows = (d / "qa.jsonl").read_text().splitlines()
            n = sum(1 for l in (d / "facts.jsonl").read_text().splitlines() if json.loads(l).get("new"))
            recs = [json.loads(l) for l in (d / "sessions.jsonl").read_text().splitlines()]
            out.append(n / len(rows) if key == "fq" else recs[-1]["home_exam"]["mrr"])
        return out
    for name in variants:
        if name == base: continue
        print(f"{name:14s} paired vs {base}: f/q {ci([a-b for a,b in zip(per(name,'fq'), per(base,'fq'))])} final {ci([a-b for a,b in zip(per(name,'fin'), per(base,'fin'))])}")
