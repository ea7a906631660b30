"""Benchmark of the simulated apartment (default scene).

Prints, with and without the TIAGo Pro model: build time, first frame (shader set-up), physics
steps per second, render milliseconds per frame, look() milliseconds (render + detector),
detections per second, and World.step() calls per second while driving; and the same look()
in the physics-only (ray-cast) world as the peer. Run: .venv/bin/python bench/bench_world.py
"""

from __future__ import annotations

import argparse
import time

from bt_robot.world import DEFAULT_SCENE, WorldConfig, load_scene, make_world


def _drive_rate(world, place: str) -> tuple[float, int]:
    world.start_navigation(place)
    n, t = 0, time.perf_counter()
    while world.navigating:
        world.step(0.1)
        n += 1
    return n / (time.perf_counter() - t), n


def _look_rate(w, frames: int) -> tuple[float, int]:
    """Seconds per look and detections in all, teleporting round four places."""
    places = ["diningtable_1", "countertop_1", "kitchen_1", "fridge_1"]
    ndet, t = 0, time.perf_counter()
    for i in range(frames):
        w.teleport(w.place_pose(places[i % len(places)]))
        ndet += len(w.look())
    return (time.perf_counter() - t) / frames, ndet


def bench_rendered(robot: str, frames: int, physics_steps: int) -> dict[str, float]:
    spec = load_scene(DEFAULT_SCENE)
    t = time.perf_counter()
    w = make_world(spec, WorldConfig(robot=robot))
    build = time.perf_counter() - t
    w.teleport(w.place_pose("diningtable_1"))
    t = time.perf_counter()
    w.look()
    first = time.perf_counter() - t
    t = time.perf_counter()
    for _ in range(physics_steps):
        w.scene.step()
    phys = physics_steps / (time.perf_counter() - t)
    cam = w.camera
    t = time.perf_counter()
    for _ in range(frames):
        w.scene.update_render()
        cam.take_picture()
        cam.get_picture("Color")
        cam.get_picture("Segmentation")
        cam.get_picture("Position")
    render_ms = (time.perf_counter() - t) / frames * 1000
    look_s, ndet = _look_rate(w, frames)
    w.teleport(w.place_pose("kitchen_1"))
    steps_per_s, n = _drive_rate(w, "bed_1")
    w.close()
    return {"build_s": build, "first_frame_s": first, "physics_steps_per_s": phys, "render_ms": render_ms,
            "look_ms": look_s * 1000, "detections_per_look": ndet / frames, "detections_per_s": ndet / (frames * look_s),
            "step_calls_per_s": steps_per_s, "step_calls": n}


def bench_geometric(frames: int) -> dict[str, float]:
    spec = load_scene(DEFAULT_SCENE)
    t = time.perf_counter()
    w = make_world(spec, WorldConfig(render=False))
    build = time.perf_counter() - t
    look_s, ndet = _look_rate(w, frames)
    w.teleport(w.place_pose("kitchen_1"))
    steps_per_s, n = _drive_rate(w, "bed_1")
    return {"build_s": build, "look_ms": look_s * 1000, "detections_per_look": ndet / frames,
            "detections_per_s": ndet / (frames * look_s), "step_calls_per_s": steps_per_s, "step_calls": n}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--physics-steps", type=int, default=500)
    args = ap.parse_args()
    rows = {}
    for robot in ("none", "tiago_pro"):
        print(f"[bench] rendered world, robot={robot} ...", flush=True)
        rows[f"render/{robot}"] = bench_rendered(robot, args.frames, args.physics_steps)
    print("[bench] physics-only world (ray casts) ...", flush=True)
    rows["raycast/none"] = bench_geometric(args.frames)
    keys = ["build_s", "first_frame_s", "physics_steps_per_s", "render_ms", "look_ms", "detections_per_look",
            "detections_per_s", "step_calls_per_s"]
    print(f"\n{'metric':22s}" + "".join(f"{k:>18s}" for k in rows))
    for k in keys:
        print(f"{k:22s}" + "".join(f"{rows[r][k]:18.2f}" if k in rows[r] else f"{'-':>18s}" for r in rows))
    a, b, c = rows["render/none"], rows["render/tiago_pro"], rows["raycast/none"]
    print(f"\nlook() with TIAGo Pro / without robot: {b['look_ms'] / a['look_ms']:.2f}x")
    print(f"look() rendered (no robot) / ray-cast: {a['look_ms'] / c['look_ms']:.1f}x")
    print(f"drive kitchen_1 -> bed_1: {b['step_calls']} step(0.1 s) calls")
    print("first_frame_s: the first world pays the renderer set-up; the second reuses its emptied render system")


if __name__ == "__main__":
    main()
