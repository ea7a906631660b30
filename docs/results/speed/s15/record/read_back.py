"""What the view's reader (load_recording) says of a run directory's tree.jsonl and robot.jsonl."""

import sys

from bt_robot.errors import DataFileError
from bt_robot.viz.run_dir import load_recording

d = sys.argv[1]
ends = {f: open(f"{d}/{f}", "rb").read()[-1:] == b"\n" for f in ("tree.jsonl", "robot.jsonl")}
try:
    r = load_recording(d)
    print(f"  read: {len(r.tree_snapshots)} tree snapshots, {len(r.robot_path)} robot states; ends with a newline: {ends}")
except DataFileError as exc:
    print(f"  DataFileError: {exc}; ends with a newline: {ends}")
