"""Does SAPIEN's first take_picture (default pack) release the GIL? A Python thread counts while it runs."""
import json, threading, time
from bt_robot.config import load_config
from bt_robot.builders import checked_settings, build_world
c = load_config(None, {"sessions": 2, "seed": 0}); c.world = {"render": True}
s = checked_settings(c); w = build_world(s.spec, s.world)
count = [0]; stop = [False]
def spin():
    while not stop[0]:
        count[0] += 1
def rate(fn):
    count[0] = 0; stop[0] = False
    t = threading.Thread(target=spin); t.start()
    t0 = time.perf_counter(); fn(); dt = time.perf_counter() - t0
    stop[0] = True; t.join()
    return dt, count[0] / dt
w.scene.update_render()
d_pic, r_pic = rate(w.camera.take_picture)
d_sleep, r_sleep = rate(lambda: time.sleep(1.0))
print(json.dumps({"first take_picture s": round(d_pic, 3), "counts/s during it": round(r_pic), "counts/s during time.sleep(1)": round(r_sleep),
                  "ratio": round(r_pic / r_sleep, 3)}))
