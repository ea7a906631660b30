"""state.json's write as bt_robot.atomic.write_text(durable=False) does it: a temporary file written, then renamed over the file; 3 x 300 writes"""
import json, os, time, tempfile
d = tempfile.mkdtemp(dir="/tmp/tick7"); p = d + "/state.json"; tmp = p + ".tmp"
data = json.dumps({"a": list(range(300))}, indent=1)
open(p, "w").write(data)
for _ in range(3):
    t_w = t_r = 0.0
    for i in range(300):
        t0 = time.perf_counter()
        with open(tmp, "w") as fh: fh.write(data)
        t1 = time.perf_counter(); os.replace(tmp, p); t2 = time.perf_counter()
        t_w += t1 - t0; t_r += t2 - t1
    print(f"write {t_w / 300 * 1e3:.3f} ms, rename over the file {t_r / 300 * 1e3:.3f} ms (mean of 300)")
