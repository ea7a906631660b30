import sys, json, time, hashlib
from pathlib import Path
t0 = time.perf_counter()
mode = sys.argv[1]
recs = [json.loads(l) for l in open(sys.argv[2])]
out = Path(sys.argv[3]); out.mkdir(exist_ok=True, parents=True)
if mode == "figure":
    import bt_robot.plotting as P
    from matplotlib.figure import Figure
    class FakePlt:
        @staticmethod
        def subplots(*a, figsize=None, **k):
            fig = Figure(figsize=figsize)
            return fig, fig.subplots(*a, **k)
    P.pyplot = lambda: FakePlt
    def save_figure(fig, path, dpi=110):
        fig.tight_layout(); path = Path(path); path.parent.mkdir(parents=True, exist_ok=True); fig.savefig(path, dpi=dpi); return path
    P.save_figure = save_figure
from bt_robot.report import plot
t1 = time.perf_counter()
plot(out, recs)
t2 = time.perf_counter()
print(mode, f"import {t1-t0:.3f} plot {t2-t1:.3f}", [hashlib.md5((out/'plots'/f).read_bytes()).hexdigest()[:10] for f in ("sessions.png", "curves.png")], sorted(m for m in sys.modules if m.startswith("matplotlib.pyplot")))
