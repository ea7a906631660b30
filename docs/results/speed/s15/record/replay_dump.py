"""Dumps what `bt-robot view RUN_DIR` replays (the tree snapshots and robot states that
bt_robot.viz.run_dir reads) as JSON, less the timings (tick_hz, tick_ms) and with the nodes'
random ids numbered by first appearance, so that two runs' replays can be compared with cmp.

    PYTHONPATH=CHECKOUT python replay_dump.py RUN_DIR OUT.json    read with CHECKOUT's code
"""

import dataclasses
import json
import sys

from bt_robot.viz.run_dir import load_recording

rec = load_recording(sys.argv[1])
ids: dict[str, int] = {}
trees = []
for s in rec.tree_snapshots:
    nodes = [(ids.setdefault(n.id, len(ids)), n.name, n.kind, n.status, None if n.parent is None else ids[n.parent],
              n.depth) for n in s.nodes]
    trees.append({"tick": s.tick, "tip": s.tip, "nodes": nodes, "blackboard": s.blackboard})
robot = [dataclasses.asdict(r) for r in rec.robot_path]
with open(sys.argv[2], "w") as fh:
    json.dump({"trees": trees, "robot": robot}, fh)
print(f"{sys.argv[1]}: {len(trees)} tree snapshots, {len(robot)} robot states, {len(ids)} node ids")
