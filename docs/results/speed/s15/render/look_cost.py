"""A look's cost (take_picture, then the Segmentation and Position fetches) with two packs, argv[1] and argv[2]:
two cameras in one world at every location of the default scene, the robot not hidden (a run hides it)."""
import json, os, sys, time
import numpy as np
from bt_robot.config import load_config
from bt_robot.builders import checked_settings, build_world
from bt_robot.world.sim import add_camera
c = load_config(None, {"sessions": 2, "seed": 0}); c.world = {"render": True}
s = checked_settings(c); w = build_world(s.spec, s.world); sapien = w._sapien; k = w.intrinsics
cams = {name: add_camera(w.scene, name, k.width, k.height, k.fovy, 0.05, 25.0, d) for name, d in zip(("one", "two"), sys.argv[1:3])}
places = sorted(p for p, pl in w.grid.places.items() if pl.kind == "location")
t = {n: [] for n in cams}
for rep in range(3):
    for p in places:
        w.teleport(w.place_pose(p)); cp = w.camera_pose(); pose = sapien.Pose(list(cp.position), list(cp.quaternion()))
        for n, cam in (cams.items() if rep % 2 == 0 else reversed(list(cams.items()))):
            cam.entity.set_pose(pose); w.scene.update_render()
            t0 = time.perf_counter(); cam.take_picture(); cam.get_picture("Segmentation"); cam.get_picture("Position")
            t[n].append(time.perf_counter() - t0)
for n in t:
    a = np.array(t[n][2:]) * 1000
    print(n, sys.argv[1 + list(t).index(n)].split("/")[-1], "looks", len(a), "ms min %.2f median %.2f max %.2f" % (a.min(), np.median(a), a.max()))
