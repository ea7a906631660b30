"""The parts of a format-1 tree.jsonl line (main's): the nodes' JSON and the board's, per line.

    python main_line_parts.py RUN_DIR
"""

import json
import statistics
import sys

d = sys.argv[1]
rows = [json.loads(line) for line in open(f"{d}/tree.jsonl")]
nodes = [len(json.dumps(r["nodes"])) for r in rows]
board = [len(json.dumps(r["blackboard"])) for r in rows]
lines = [len(line) for line in open(f"{d}/tree.jsonl")]
print(f"{d}: {len(rows)} lines of {len(rows[0]['nodes'])} nodes; median bytes a line: the whole line "
      f"{statistics.median(lines):.0f}, its nodes {statistics.median(nodes):.0f}, its blackboard {statistics.median(board):.0f} "
      f"({len(rows[0]['blackboard'])} entries)")
