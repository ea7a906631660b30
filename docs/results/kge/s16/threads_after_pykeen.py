"""Per-thread CPU ticks of the process while ours trains, before and after PyKEEN fits: does PyKEEN
leave a thread that competes for the two cores?

    .venv/bin/python docs/results/kge/s16/threads_after_pykeen.py
"""
import sys, time, torch, os
ROOT = __import__("pathlib").Path(__file__).resolve().parents[4]
sys.path.insert(0, str(ROOT / "bench")); sys.path.insert(0, str(ROOT))
from bench_kge_tuned import Ours, PyKEEN, study
torch.set_num_threads(2)
def tasks():
    out = {}
    for t in os.listdir("/proc/self/task"):
        try:
            f = open(f"/proc/self/task/{t}/stat").read()
            name = open(f"/proc/self/task/{t}/comm").read().strip()
        except OSError:
            continue
        parts = f.rsplit(")", 1)[1].split()
        out[t] = (name, int(parts[11]) + int(parts[12]))
    return out
o = Ours("complex", 2, 0); oc = o.epoch_call(10)
def me(tag):
    a = tasks(); t0 = time.time(); xs = [oc() * 1e3 for _ in range(30)]; dt = time.time() - t0; b = tasks()
    use = {k: (b[k][0], b[k][1] - a.get(k, (0, 0))[1]) for k in b}
    print(f"{tag}: min {min(xs):.2f} ms over {dt:.1f} s; threads (name, ticks): {sorted(use.values(), key=lambda x: -x[1])}", flush=True)
me("fresh")
pk = PyKEEN("complex", 0)
params = {"lr": 0.0547, "reg_weight": 0.0868, "batch_size": 64, "label_smoothing": 0.0}
for _ in range(3): pk.fit(params)
me("after 3 PyKEEN fits")
time.sleep(3)
me("after 3 s sleep")
