"""Names of the continual strategies and their parsing (no torch import: the CLI uses it).

The names come from the registries: data parts :data:`bt_robot.kge.data_parts.REGISTRY`,
regularisers :data:`bt_robot.kge.regularisers.REGISTRY`.
"""

from __future__ import annotations

from bt_robot.errors import UserError
from bt_robot.kge.data_parts import REGISTRY as DATA
from bt_robot.kge.regularisers import REGISTRY

DATA_PARTS = tuple(DATA)
REG_PARTS = tuple(REGISTRY)
# every data part, every regulariser alone (on finetune), and with replay
ALL_STRATEGIES = ("finetune", "offline", *REG_PARTS, "replay", *(f"replay+{r}" for r in REG_PARTS))


def parse_strategy(spec: str) -> tuple[str, list[str]]:
    """``"replay+ewc"`` -> ("replay", ["ewc"]); a lone regulariser implies finetune."""
    parts = [p.strip().lower() for p in spec.split("+") if p.strip()]
    data = [p for p in parts if p in DATA_PARTS]
    regs = [p for p in parts if p in REGISTRY]
    unknown = [p for p in parts if p not in DATA_PARTS and p not in REGISTRY]
    if unknown or len(data) > 1 or not parts:
        raise UserError(f"strategy {spec!r}: expected one of {', '.join(DATA_PARTS)} optionally joined with "
                        f"{', '.join(REGISTRY)} by '+' (e.g. replay+ewc), or 'all' on the command line")
    if data and DATA[data[0]].reinitialise and regs:
        raise UserError(f"strategy {spec!r}: offline retrains from scratch, a regulariser has nothing to hold")
    return (data[0] if data else "finetune"), regs
