"""The SAPIEN world: builds, renders, detects through segmentation; closes and rebuilds."""

from __future__ import annotations

import numpy as np
import pytest

from bt_robot.errors import UserError
from bt_robot.world import DEFAULT_SCENE, NoiseConfig, Pose2D, WorldConfig, generate_scene, load_scene, make_world


@pytest.mark.sim
@pytest.mark.slow
def test_default_scene_with_tiago_pro_renders_and_detects_the_mug(default_world):
    w = default_world
    spec = w.spec
    assert w.robot is not None and "head_1_joint" in w._joint_index
    assert max(w.settle_drift.values()) < 0.02  # objects rest where the file says
    w.start_navigation("diningtable_1")
    while w.navigating:
        w.step(0.5)
    dets = {d.instance: d for d in w.look()}
    frame = w.last_frame()
    assert frame is not None and frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image
    assert "mug_2" in dets, sorted(dets)
    d = dets["mug_2"]
    truth = next(b for b in w.object_boxes if b.name == "mug_2")
    assert d.label == "mug.o" and d.location == "diningtable_1" and d.relation == "on" and d.room == "kitchen_1"
    assert np.allclose(d.position, truth.center, atol=0.06)
    # nothing from another room: walls hide them
    assert all(spec.room_of_object(i) == "kitchen_1" for i in dets), sorted(dets)
    # stepping physics (not needed by the world, but allowed) leaves the robot as posed
    q0 = w.robot.get_qpos().copy()
    for _ in range(300):
        w.scene.step()
    assert np.allclose(w.robot.get_qpos(), q0, atol=1e-3)
    assert np.allclose(w.robot.get_root_pose().p[:2], [w.robot_pose().x, w.robot_pose().y], atol=1e-4)


@pytest.mark.sim
@pytest.mark.slow
def test_rendered_detector_respects_walls(walled_scene, open_scene):
    cfg = WorldConfig(robot="none", noise=NoiseConfig.none())
    seen = {}
    for name, spec in (("walled", walled_scene), ("open", open_scene)):
        w = make_world(spec, cfg)  # several SAPIEN scenes in one process, closed in turn
        try:
            w.teleport(Pose2D(0.8, 2.0, 0.0))
            seen[name] = {d.instance for d in w.look()}
        finally:
            w.close()
    assert "mug_1" in seen["walled"] and "mug_2" not in seen["walled"]
    assert {"mug_1", "mug_2"} <= seen["open"]


@pytest.mark.sim
def test_generated_scene_builds():
    spec = generate_scene(4)
    w = make_world(spec, WorldConfig(robot="none"))
    try:
        assert len(w._obj_entities) == len(spec.objects)
        w.start_navigation(spec.locations[0].name)
        while w.navigating:
            w.step(1.0)
        assert w.robot_pose() == w.place_pose(spec.locations[0].name)
    finally:
        w.close()


def test_missing_vulkan_device_tells_what_to_install(monkeypatch):
    sapien = pytest.importorskip("sapien")

    def fail(*a, **k):
        raise RuntimeError("failed to find a rendering device")

    monkeypatch.setattr(sapien, "Scene", fail)
    spec = load_scene(DEFAULT_SCENE)
    with pytest.raises(UserError, match="mesa-vulkan-drivers") as err:
        make_world(spec, WorldConfig(robot="none"))
    assert "render=False" in str(err.value)


@pytest.mark.sim
def test_closed_world_leaves_nothing_in_the_reused_renderer(walled_scene):
    from bt_robot.world import SMALL_SCENE

    w1 = make_world(load_scene(SMALL_SCENE), WorldConfig(robot="none"))
    n1 = len(w1.scene.render_system.render_bodies)
    w1.close()
    w2 = make_world(walled_scene, WorldConfig(robot="none"))
    try:
        bodies = w2.scene.render_system.render_bodies
        names = {b.entity.name for b in bodies}
        assert "fridge_1" not in names and "sofa_1" not in names and "diningtable_1" in names
        assert n1 > 0 and len(bodies) == len(w2.scene.render_system.render_bodies)
        assert w2.look() is not None
    finally:
        w2.close()
    assert w1.closed and w2.closed


@pytest.mark.sim
def test_relocated_object_moves_in_the_rendered_world():
    from bt_robot.world import SMALL_SCENE

    w = make_world(load_scene(SMALL_SCENE), WorldConfig(robot="none", noise=NoiseConfig.none()))
    try:
        w.relocate_object("apple_1", "sofa_1", "on")
        w.teleport(w.place_pose("sofa_1"))
        dets = {d.instance: d for d in w.look()}
        assert dets["apple_1"].location == "sofa_1" and dets["apple_1"].relation == "on"
    finally:
        w.close()


@pytest.mark.sim
def test_an_arriving_object_appears_in_the_rendered_world_at_rest():
    from bt_robot.world import SMALL_SCENE

    w = make_world(load_scene(SMALL_SCENE), WorldConfig(robot="none", noise=NoiseConfig.none()))
    try:
        w.teleport(w.place_pose("sofa_1"))
        assert "vase_1" not in {d.instance for d in w.scan()}
        assert w.set_session(2) == ["vase_1"]
        w.step(5.0)  # it is put down at rest and stays on the sofa
        dets = {d.instance: d for d in w.scan()}
        assert dets["vase_1"].location == "sofa_1" and dets["vase_1"].relation == "on"
    finally:
        w.close()
