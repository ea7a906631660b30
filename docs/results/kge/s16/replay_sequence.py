"""Replays bench_kge_tuned.py's ComplEx section (ours' study and test, PyKEEN's study, the stop pairs) in one process
at 2 threads, timing ours' per-epoch call after each step: is a slow per-epoch figure the process's state?

    .venv/bin/python docs/results/kge/s16/replay_sequence.py best|1se
"""
import sys, time, torch, json
ROOT = __import__("pathlib").Path(__file__).resolve().parents[4]
sys.path.insert(0, str(ROOT / "bench")); sys.path.insert(0, str(ROOT))
from bench_kge_tuned import Ours, PyKEEN, study, n_train_queries, stop_pair
torch.set_num_threads(2)
rule = sys.argv[1]
o = Ours("complex", 2, 0)
st = study(o.fit, 20, 0, "ours", rule, n_train_queries(o.splits["train"]))
o.test(st["best"])
oc = o.epoch_call(10)
def me(tag): 
    xs = [oc() * 1e3 for _ in range(7)]
    print(f"{tag}: ours per epoch min {min(xs):.2f} ms, all {[round(x, 2) for x in xs]}", flush=True)
me("after ours study")
pk = PyKEEN("complex", 0)
p = study(pk.fit, 20, 0, "pk", rule, 0)
pk.test(p["best"]); pc = pk.epoch_call(10)
me("after PyKEEN study")
a, b = stop_pair(lambda: o.fit(st["best"]["params"]), lambda: pk.fit(p["best"]["params"]), 5, (st["best"], p["best"]))
print("stops", [round(x, 3) for x in a])
me("after stop pairs")
del st; import gc; gc.collect()
me("after dropping ours' study models")
junk = [torch.empty(1000 + 37 * i) for i in range(200)]
me("after 200 odd allocations kept")
