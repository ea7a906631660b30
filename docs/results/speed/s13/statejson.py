import time, statistics, os, json, sys
from bt_robot import atomic
from pathlib import Path
d = Path("/tmp/speed13/wt"); d.mkdir(exist_ok=True)
data = {"clock_elapsed": 1234.5, "battery": 0.7, "ticks": 5000, "session": 1, "measurement": {"counters": {f"k{i}": i for i in range(40)}, "at_session_start": {f"k{i}": i for i in range(40)}}}
def falloc(path, text):
    path = Path(path); tmp = path.with_name(path.name + ".tmp"); b = text.encode()
    with tmp.open("wb") as fh:
        os.posix_fallocate(fh.fileno(), 0, len(b)); fh.write(b)
    os.replace(tmp, path)
for rnd in range(3):
    for label, f in [("write_json non-durable", lambda: atomic.write_json(d / "state.json", data, durable=False)),
                     ("fallocate first", lambda: falloc(d / "state2.json", json.dumps(data, indent=1, default=str)))]:
        ts = []
        for i in range(150):
            t = time.perf_counter(); f(); ts.append(time.perf_counter() - t)
        print(label, f"median {statistics.median(ts)*1e3:.3f} ms max {max(ts)*1e3:.2f} sum {sum(ts)*1e3:.0f} ms")
