"""report.plot's two figures, in a process with torch, numpy and matplotlib imported and the collector frozen: the time of
each step (subplots and plotting, tight_layout, savefig), three draws each, medians."""
import gc, statistics, sys, time
from pathlib import Path
import numpy, torch, matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import bt_robot.plotting as P
import bt_robot.report as R
gc.freeze()
recs = R.read_records(Path(sys.argv[1]))
steps = {}
def save_figure(fig, path, dpi=110):
    t0 = time.perf_counter(); fig.tight_layout(); t1 = time.perf_counter()
    fig.set_layout_engine(None); fig.savefig(path, dpi=dpi); t2 = time.perf_counter(); plt.close(fig)
    steps.setdefault(f"{Path(path).name} tight_layout", []).append(t1 - t0)
    steps.setdefault(f"{Path(path).name} savefig", []).append(t2 - t1)
    return Path(path)
P.save_figure = save_figure
out = Path(sys.argv[2]); out.mkdir(parents=True, exist_ok=True)
for i in range(4):
    t = time.perf_counter(); R.plot(out, recs); steps.setdefault("the whole plot()", []).append(time.perf_counter() - t)
for k, v in steps.items():
    v = v[1:]  # the first draw (fonts loaded, caches filled) left out
    print(f"{k:28s} median {statistics.median(v) * 1000:6.1f} ms (of {len(v)}: {', '.join(f'{x * 1000:.0f}' for x in v)})")
