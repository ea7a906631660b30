"""a py-spy raw file's samples under RobotRun.run: inclusive and own shares by function"""
import collections, sys
incl = collections.Counter(); own = collections.Counter(); inrun = 0
for line in open(sys.argv[1]):
    stack, n = line.rsplit(" ", 1); n = int(n); frames = stack.split(";")
    if not any("run (bt_robot/robot.py" in f for f in frames): continue
    inrun += n; seen = set()
    for f in frames:
        key = f.split(" (")[0] + " (" + f.split(" (")[1].split(":")[0] + ")" if " (" in f else f
        if key not in seen: incl[key] += n; seen.add(key)
    last = frames[-1]; own[last.split(" (")[0] + " " + (last.split(" (")[1].split(":")[0] if " (" in last else "")] += n
print("samples under RobotRun.run", inrun)
for k, v in incl.most_common(60): print(f"{v / inrun * 100:5.1f}% {k}")
print("--- own")
for k, v in own.most_common(20): print(f"{v / inrun * 100:5.1f}% {k}")
