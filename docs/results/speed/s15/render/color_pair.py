import sys, math
import numpy as np
from bt_robot.config import load_config
from bt_robot.builders import checked_settings, build_world
from bt_robot.world.api import Pose2D
import matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot as plt
c = load_config(None, {"sessions": 2, "seed": 0}); c.world = {"render": True}
s = checked_settings(c); w = build_world(s.spec, s.world); sapien = w._sapien; k = w.intrinsics
other = sapien.render.RenderCameraComponent(k.width, k.height, sys.argv[1])
other.set_fovy(k.fovy, compute_x=True); other.near = 0.05; other.far = 25.0
mount = sapien.Entity(); mount.add_component(other); w.scene.add_entity(mount)
fig, ax = plt.subplots(3, 2, figsize=(9, 10))
for r, (x, y, yaw) in enumerate([(5.91, 2.25, 0.3), (3.05, 3.25, 2.0), (1.56, 4.86, -1.0)]):
    w.teleport(Pose2D(x, y, yaw)); cp = w.camera_pose(); pose = sapien.Pose(list(cp.position), list(cp.quaternion()))
    w.camera.entity.set_pose(pose); mount.set_pose(pose); w._show_robot(False); w.scene.update_render()
    w.camera.take_picture(); other.take_picture()
    for j, cam in enumerate((w.camera, other)):
        ax[r, j].imshow((np.clip(cam.get_picture("Color")[..., :3], 0, 1) * 255).astype(np.uint8)); ax[r, j].axis("off")
ax[0, 0].set_title("SAPIEN default pack"); ax[0, 1].set_title("head pack")
fig.tight_layout(); fig.savefig(sys.argv[2], dpi=70)
