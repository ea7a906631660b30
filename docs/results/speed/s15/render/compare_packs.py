"""Same pose, two head cameras: the world's head camera vs one with the pack in argv[1]; compare
Segmentation ([..., :2]), Position ([..., :3]) and Color. Run with PYTHONPATH at a checkout: main's head camera
is on SAPIEN's default pack. N random poses (seeded)."""
import math, os, sys, time
import numpy as np
from bt_robot.config import load_config
from bt_robot.builders import checked_settings, build_world
from bt_robot.world.api import Pose2D

pack = sys.argv[1]
c = load_config(None, {"sessions": 2, "seed": 0}); c.world = {"render": True}
s = checked_settings(c)
w = build_world(s.spec, s.world)
sapien = w._sapien
k = w.intrinsics
other = sapien.render.RenderCameraComponent(k.width, k.height, pack)
other.set_fovy(k.fovy, compute_x=True); other.near = 0.05; other.far = 25.0
mount = sapien.Entity(); mount.add_component(other); w.scene.add_entity(mount)
rng = np.random.default_rng(0)
n_bad = 0; n = 0; maxdiff = 0.0; colour_diffs = []
for i in range(int(os.environ.get("N", "30"))):
    # walk to random free cells
    x, y = rng.uniform(0.5, 9.0), rng.uniform(0.5, 7.0)
    try:
        w.teleport(Pose2D(x, y, rng.uniform(-math.pi, math.pi)))
    except Exception as e:
        continue
    cp = w.camera_pose()
    pose = sapien.Pose(list(cp.position), list(cp.quaternion()))
    w.camera.entity.set_pose(pose); mount.set_pose(pose)
    w._show_robot(False); w.scene.update_render()
    w.camera.take_picture(); other.take_picture()
    w._show_robot(True)
    s0 = w.camera.get_picture("Segmentation"); s1 = other.get_picture("Segmentation")
    p0 = w.camera.get_picture("Position"); p1 = other.get_picture("Position")
    n += 1
    same = np.array_equal(s0[..., :2], s1[..., :2]) and np.array_equal(p0[..., :3], p1[..., :3])
    d = float(np.abs(p0[..., :3] - p1[..., :3]).max())
    maxdiff = max(maxdiff, d)
    segdiff = int((s0[..., 1] != s1[..., 1]).sum())
    dm = np.abs(p0[..., :3] - p1[..., :3]).max(-1)
    bad = dm > 0
    bg = s0[..., 1] == 0
    print("   differing px", int(bad.sum()), "of which background", int((bad & bg).sum()), "px >1e-4", int((dm > 1e-4).sum()),
          "bg pos0 sample", p0[bg][:1], "bg pos1", p1[bg][:1])
    c0 = (np.clip(w.camera.get_picture("Color")[..., :3], 0, 1) * 255).astype(int)
    c1 = (np.clip(other.get_picture("Color")[..., :3], 0, 1) * 255).astype(int)
    colour_diffs.append(float(np.abs(c0 - c1).mean()))
    if not same:
        n_bad += 1
    print(i, round(x, 2), round(y, 2), "same" if same else f"DIFF pos max {d:.3g} seg px {segdiff}", "objects", len(np.unique(s0[..., 1])),
          "w0", np.unique(p0[..., 3])[:3], "w1", np.unique(p1[..., 3])[:3], p0.dtype, s0.dtype, s0.shape, p1.dtype, s1.dtype)
print("poses", n, "differing", n_bad, "max |dpos|", maxdiff)
print("Color, mean |difference| in levels of 255 per pose: min %.2f median %.2f max %.2f" % (
    min(colour_diffs), float(np.median(colour_diffs)), max(colour_diffs)))
