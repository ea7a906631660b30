"""A run with report.plot left out: the floor a plot drawn elsewhere would leave (measuring only)."""
# a run with report.plot left out (a lower bound of what a plot drawn elsewhere would leave)
import sys
from pathlib import Path
import bt_robot.report as R
R.plot = lambda run_dir, records: [Path(run_dir) / "plots" / "sessions.png", Path(run_dir) / "plots" / "curves.png"]
from bt_robot.cli import entry
sys.argv[0] = "bt-robot"
entry()
