"""Names of the continual strategies and their parsing (no torch import: the CLI uses it)."""

from __future__ import annotations

from bt_robot.errors import UserError

DATA_PARTS = ("finetune", "offline", "replay")
REG_PARTS = ("l2", "ewc", "distill")
ALL_STRATEGIES = ("finetune", "offline", "l2", "ewc", "distill", "replay", "replay+l2", "replay+ewc", "replay+distill")


def parse_strategy(spec: str) -> tuple[str, list[str]]:
    """``"replay+ewc"`` -> ("replay", ["ewc"]); a lone regulariser implies finetune."""
    parts = [p.strip().lower() for p in spec.split("+") if p.strip()]
    data = [p for p in parts if p in DATA_PARTS]
    regs = [p for p in parts if p in REG_PARTS]
    unknown = [p for p in parts if p not in DATA_PARTS + REG_PARTS]
    if unknown or len(data) > 1 or not parts:
        raise UserError(f"strategy {spec!r}: expected one of {', '.join(DATA_PARTS)} optionally joined with "
                        f"{', '.join(REG_PARTS)} by '+' (e.g. replay+ewc), or 'all' on the command line")
    if data == ["offline"] and regs:
        raise UserError(f"strategy {spec!r}: offline retrains from scratch, a regulariser has nothing to hold")
    return (data[0] if data else "finetune"), regs
