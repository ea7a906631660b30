"""mtune.py VARIANTS.json LO HI RUNS JOBS [SESSIONS]: runs each variant ([run] settings over the
defaults, as experiment mistakes' settings are) on seeds LO..HI with `trust, error 0` as the
reference, and prints per variant: questions, questions / the reference's (paired by seed), false
share, new facts, final home exam MRR (mean ± 95 % t over seeds), and where the questions went."""
import collections, json, sys, statistics as st
from pathlib import Path

from scipy import stats

from bt_robot.experiments.curve import Setting, run_grid
from bt_robot.experiments.mistakes import household_truth, score_run

raw = json.loads(Path(sys.argv[1]).read_text())
lo, hi, runs, jobs = int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4]), int(sys.argv[5])
sessions = int(sys.argv[6]) if len(sys.argv) > 6 else 3
REF = "trust0"
raw = {REF: {"human_error_rate": 0.0, "belief": {"model": "trust"}}, **raw}
import os
seeds = list(range(lo, hi + 1))
dirs = {}
groups = {}  # a variant may be {"toml": {...}, "env": {...}}: its runs made with those variables set
for k, v in raw.items():
    env = v.get("env", {}) if "toml" in v else {}
    groups.setdefault(tuple(sorted(env.items())), []).append(Setting(k, {"sessions": sessions, **v.get("toml", v)}))
for env, settings in groups.items():
    saved = dict(os.environ)
    os.environ.update(dict(env))
    dirs.update(run_grid(settings, seeds, runs, jobs, log=lambda s: None))
    os.environ.clear(); os.environ.update(saved)
dirs = {k: dirs[k] for k in raw}
truth = household_truth()
scores = {k: [score_run(d, truth) for d in ds] for k, ds in dirs.items()}


def ci(xs, f="{:.3f}"):
    m = st.mean(xs)
    h = stats.t.ppf(0.975, len(xs) - 1) * st.stdev(xs) / len(xs) ** 0.5 if len(xs) > 1 else 0
    return f"{f.format(m)}±{f.format(h)}"


for k, sc in scores.items():
    ratio = [s.questions / r.questions for s, r in zip(sc, scores[REF])]
    print(f"{k:22s} q {ci([s.questions for s in sc], '{:.1f}')} ratio {ci(ratio)} "
          f"false {ci([s.false_share for s in sc])} new {ci([s.new for s in sc], '{:.1f}')} "
          f"final {ci([s.home_mrr for s in sc])} doubted {ci([s.doubted for s in sc], '{:.1f}')}")
    where = collections.Counter()
    for d in dirs[k]:
        for line in (d / "qa.jsonl").read_text().splitlines():
            r = json.loads(line)
            where[(r["kind"], r["outcome"])] += 1
    print("    per run:", {f"{a}/{b}": round(n / len(seeds), 1) for (a, b), n in sorted(where.items())})
