"""The one way the project gets matplotlib (file-only, Agg) and writes a figure to a PNG."""

from __future__ import annotations

from pathlib import Path


def pyplot():
    """matplotlib.pyplot on the file-only Agg backend (imported only when a plot is drawn)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path | str, dpi: int = 110) -> Path:
    """Lays the figure out, writes it to ``path`` (creating its folder) and closes it."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    # tight_layout leaves a placeholder layout engine on the figure, and savefig draws a figure
    # that has one twice (once to lay it out); laid out already, it is drawn once (the same PNG bytes: tests/test_plotting.py)
    fig.set_layout_engine(None)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
