"""PNGs drawn through bt_robot.plotting.save_figure by the code on PYTHONPATH: the report's plots for two runs, a
synthetic figure (imshow, fill_between, text, legend, width ratios) at the default dpi; md5 of each file."""
import hashlib, sys
from pathlib import Path
import numpy as np
from bt_robot.plotting import pyplot, save_figure
from bt_robot.report import plot, read_records
out = Path(sys.argv[1]); out.mkdir(parents=True, exist_ok=True)
files = []
for run in sys.argv[2:]:
    files += plot(Path(run), read_records(Path(run))) and [Path(run) / "plots" / "sessions.png", Path(run) / "plots" / "curves.png"]
plt = pyplot()
fig, axes = plt.subplots(1, 3, figsize=(12, 4), gridspec_kw={"width_ratios": [1, 1, 1.3]})
axes[0].imshow(np.arange(64 * 48 * 3, dtype=np.uint8).reshape(48, 64, 3)); axes[0].axis("off"); axes[0].set_title("img", fontsize=9)
x = np.linspace(0, 3, 30); axes[1].plot(x, np.sin(x), "o-", label="sin"); axes[1].fill_between(x, np.sin(x) - .2, np.sin(x) + .2, alpha=.12)
axes[1].legend(fontsize=7); axes[2].text(0.5, 0.5, "no rendering", ha="center"); axes[2].set(title="t", xlabel="session", ylim=(0, 1))
files.append(save_figure(fig, out / "synthetic.png"))
for f in files:
    print(hashlib.md5(f.read_bytes()).hexdigest(), f.name)
