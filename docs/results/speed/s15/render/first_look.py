"""Time a fresh process's first SAPIEN look and the next ones, as a run builds its world."""
import json, os, sys, time
T0 = time.perf_counter()
from bt_robot.config import load_config
from bt_robot.builders import checked_settings, build_world

def main():
    n = int(os.environ.get("LOOKS", "6"))
    c = load_config(None, {"sessions": 2, "seed": 0})
    c.world = {"render": True}
    s = checked_settings(c)
    if os.environ.get("SHADER"):
        import sapien
        sapien.render.set_camera_shader_dir(os.environ["SHADER"])
    t = time.perf_counter()
    w = build_world(s.spec, s.world)
    t_build = time.perf_counter() - t
    sapien = w._sapien
    cam = w.camera
    out = {"shader_dir": sapien.render.get_camera_shader_dir(), "build_s": round(t_build, 3),
           "size": [w.intrinsics.width, w.intrinsics.height]}
    parts = []
    for i in range(n):
        t0 = time.perf_counter()
        cp = w.camera_pose()
        cam.entity.set_pose(sapien.Pose(list(cp.position), list(cp.quaternion())))
        w._show_robot(False)
        w.scene.update_render()
        t1 = time.perf_counter()
        cam.take_picture()
        t2 = time.perf_counter()
        seg = cam.get_picture("Segmentation")
        t3 = time.perf_counter()
        pos = cam.get_picture("Position")
        t4 = time.perf_counter()
        w._show_robot(True)
        parts.append({"update_render": round(t1 - t0, 4), "take_picture": round(t2 - t1, 4),
                      "seg": round(t3 - t2, 4), "pos": round(t4 - t3, 4)})
    t = time.perf_counter(); col = cam.get_picture("Color"); tc = time.perf_counter() - t
    out["first_color_s"] = round(tc, 4)
    out["looks"] = parts
    out["process_s"] = round(time.perf_counter() - T0, 3)
    print(json.dumps(out))

main()
