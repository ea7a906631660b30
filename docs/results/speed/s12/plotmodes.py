"""report.plot drawn three ways in a fresh process (matplotlib imported inside the timing, torch and numpy before it, the
collector frozen as in a run): 'pyplot' (main's plotting), 'noengine' (the same, with the layout engine tight_layout
leaves behind removed, so savefig does not draw the figure once more before drawing it), 'figure' (that, and
matplotlib.figure.Figure with an Agg canvas instead of pyplot); md5 of each PNG."""
import gc, hashlib, sys, time
from pathlib import Path
import numpy, torch  # in a run both are in before the report
gc.freeze()
mode, src, out = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
import bt_robot.plotting as P
from bt_robot.report import plot, read_records
recs = read_records(src)
out.mkdir(parents=True, exist_ok=True)
t0 = time.process_time()
if mode in ("noengine", "figure"):
    def save_figure(fig, path, dpi=110):
        fig.tight_layout()
        fig.set_layout_engine(None)
        path = Path(path); path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=dpi)
        if mode == "noengine":
            import matplotlib.pyplot as plt
            plt.close(fig)
        return path
    P.save_figure = save_figure
if mode == "figure":
    class Lean:
        @staticmethod
        def subplots(*a, figsize=None, **k):
            from matplotlib.figure import Figure
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            fig = Figure(figsize=figsize)
            FigureCanvasAgg(fig)
            return fig, fig.subplots(*a, **k)
    P.pyplot = lambda: Lean
plot(out, recs)
t1 = time.process_time()
print(f"{mode:9s} {src.name:6s} import+plot cpu {t1 - t0:.3f} s", [hashlib.md5((out / 'plots' / f).read_bytes()).hexdigest()[:10] for f in ("sessions.png", "curves.png")],
      "pyplot imported" if "matplotlib.pyplot" in sys.modules else "no pyplot")
