"""Tiny graphs and configs for the KGE tests (imported by the test modules)."""

from __future__ import annotations

from bt_robot.kge import KGEConfig


def tiny_config(**kw: object) -> KGEConfig:
    base = dict(dim=16, epochs=15, patience=5, batch_size=32, seed=0, threads=1)
    base.update(kw)
    return KGEConfig(**base)  # type: ignore[arg-type]


def grid_graph(prefix: str, n: int = 8) -> list[tuple[str, str, str]]:
    """A small structured graph: objects in rooms, rooms have types."""
    out = []
    for i in range(n):
        o, room = f"{prefix}obj{i}.o", f"{prefix}room{i % 3}.r"
        out.append((o, "InRoom", room))
        out.append((o, "Near", f"{prefix}obj{(i + 1) % n}.o"))
        out.append((o, "HasMat", f"{prefix}mat{i % 2}.m"))
    return out


