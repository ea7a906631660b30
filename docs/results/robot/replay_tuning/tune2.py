"""tune2.py VARIANTS.json LO HI RUNS JOBS: gain runs (6 sessions, error 0); prints questions, final home MRR,
offline on the same facts, and the paired gap (mean, 95% t)."""
import json, subprocess, sys, os, statistics as st
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
sys.path.insert(0, os.environ.get("PYTHONPATH", "/work/main"))
variants = json.loads(Path(sys.argv[1]).read_text())
lo, hi, runs, jobs = int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4]), int(sys.argv[5])
py = "/work/main/.venv/bin/python"
def one(name, toml, seed):
    d = runs / f"{name}_s{seed}"
    if not (d / "done").exists():
        subprocess.run(["rm", "-rf", str(d)]); d.parent.mkdir(parents=True, exist_ok=True)
        cfg = runs / f"{name}.toml"; cfg.write_text(toml)
        with open(str(d) + ".log", "w") as log:
            rc = subprocess.run([py, "-m", "bt_robot.cli", "run", "--no-render", "--seed", str(seed), "--sessions", "6",
                                 "--config", str(cfg), "--run-dir", str(d)], stdout=log, stderr=subprocess.STDOUT).returncode
        (d / "done").write_text(str(rc))
    from bt_robot.experiments.bounds import bounds
    return bounds(d)
with ThreadPoolExecutor(jobs) as ex:
    got = dict(zip([(n, s) for n in variants for s in range(lo, hi + 1)],
                   ex.map(lambda a: one(*a), [(n, t, s) for n, t in variants.items() for s in range(lo, hi + 1)])))
from bt_robot.report import read_records
from scipy import stats
def ci(xs):
    m = st.mean(xs); h = stats.t.ppf(0.975, len(xs)-1) * st.stdev(xs) / len(xs) ** 0.5
    return f"{m:.3f}±{h:.3f}"
for name in variants:
    fin, off, q = [], [], []
    for s in range(lo, hi + 1):
        d = runs / f"{name}_s{s}"
        fin.append(read_records(d)[-1]["home_exam"]["mrr"]); off.append(got[(name, s)]["offline_same_facts"])
        q.append(len((d / "qa.jsonl").read_text().splitlines()))
    print(f"{name:12s} q {ci(q)} final {ci(fin)} offline {ci(off)} gap {ci([a - b for a, b in zip(fin, off)])}")
