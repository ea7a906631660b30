"""The kinds of line in a format-2 tree.jsonl and robot.jsonl: how many, their mean size.

    python line_sizes.py RUN_DIR
"""

import json
import sys

d = sys.argv[1]
kinds: dict[str, list[int]] = {}
for line in open(f"{d}/tree.jsonl"):
    row = json.loads(line)
    kind = "shape" if "shape" in row else "whole board" if "board" in row else "changes" if "changed" in row else "no change"
    kinds.setdefault(kind, []).append(len(line))
for line in open(f"{d}/robot.jsonl"):
    kind = "robot: changes" if '"delta":true' in line else "robot: whole"
    kinds.setdefault(kind, []).append(len(line))
for kind, sizes in kinds.items():
    print(f"{d}: {kind}: {len(sizes)} lines, {sum(sizes)} bytes, {sum(sizes) / len(sizes):.0f} a line")
