"""A run with report.plot drawn by a child process started first (it imports matplotlib while the run starts;
the prototype measured against the in-process plot, not adopted)."""
# prototype: report.plot drawn by a child process started first (it imports matplotlib while the run starts)
import json, subprocess, sys, os
from pathlib import Path
child = subprocess.Popen([sys.executable, "-c", """
import json, sys
from pathlib import Path
from bt_robot.plotting import pyplot
pyplot()
from bt_robot.report import plot
req = json.loads(sys.stdin.read())
print(json.dumps([str(p) for p in plot(Path(req['run_dir']), req['records'])]))
"""], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
import bt_robot.report as R
def plot(run_dir, records):
    out, _ = child.communicate(json.dumps({"run_dir": str(run_dir), "records": records}))
    return [Path(p) for p in json.loads(out)]
R.plot = plot
from bt_robot.cli import entry
sys.argv[0] = "bt-robot"
entry()
