"""bt_robot.plotting: a figure is laid out once and drawn once, to the same PNG as matplotlib's own
tight_layout + savefig."""

from __future__ import annotations

from pathlib import Path

import pytest

from bt_robot.plotting import pyplot, save_figure


def _figure():
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(6, 3))
    axes[0].plot([1, 2, 3], [0.2, 0.5, 0.4], "o-", label="a long label on the left")
    axes[0].set(title="a title", xlabel="session", ylim=(0, 1))
    axes[0].legend(fontsize=7)
    axes[1].plot([1, 2], [3, 1], "s--")
    axes[1].set(title="another", xlabel="epoch")
    return fig


def test_drawn_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.figure import Figure

    draws = []
    real = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: (draws.append(renderer), real(self, renderer))[1])
    path = save_figure(_figure(), tmp_path / "sub" / "f.png", dpi=60)
    assert path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(draws) == 1  # savefig's layout draw is not made: tight_layout has laid it out


def test_the_same_png_as_tight_layout_and_savefig(tmp_path: Path) -> None:
    plt = pyplot()
    ours = save_figure(_figure(), tmp_path / "ours.png", dpi=60)
    fig = _figure()
    fig.tight_layout()
    fig.savefig(tmp_path / "theirs.png", dpi=60)
    plt.close(fig)
    assert ours.read_bytes() == (tmp_path / "theirs.png").read_bytes()
    assert plt.get_fignums() == []  # save_figure closed its figure
