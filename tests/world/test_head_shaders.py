"""The cameras' shader pack (bt_robot/world/shaders/head) gives the detector's pictures,
Segmentation and Position, bit for bit as SAPIEN's default pack does, and a colour image within a
level of 255 of the default pack's on average."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bt_robot.world.camera import CameraPose
from bt_robot.world.sim import HEAD_SHADER_DIR, add_camera


@pytest.mark.sim
@pytest.mark.slow
def test_head_pack_segmentation_and_position_equal_sapien_default_pack(default_world):
    w = default_world
    assert w.camera is not None and w.robot is not None
    k = w.intrinsics
    # the same camera with SAPIEN's own pack, posed as the head camera before each picture
    peer = add_camera(w.scene, "peer", k.width, k.height, k.fovy, 0.05, 25.0)
    places = sorted(p for p, pl in w.grid.places.items() if pl.kind == "location")
    seen: set[int] = set()
    for i, place in enumerate(places):
        w.teleport(w.place_pose(place))
        w.set_head_pan((-0.6, 0.0, 0.6)[i % 3])
        w.look()  # poses the head camera and takes its picture, the robot hidden
        peer.entity.set_pose(w.camera.entity.get_pose())
        w._show_robot(False)
        w.scene.update_render()
        peer.take_picture()
        w._show_robot(True)
        seg, peer_seg = w.camera.get_picture("Segmentation"), peer.get_picture("Segmentation")
        pos, peer_pos = w.camera.get_picture("Position"), peer.get_picture("Position")
        assert seg.shape == peer_seg.shape == (k.height, k.width, 4) and seg.dtype == peer_seg.dtype
        assert np.array_equal(seg[..., :2], peer_seg[..., :2]), place
        assert pos.dtype == peer_pos.dtype == np.float32
        assert np.array_equal(pos[..., :3], peer_pos[..., :3]), place
        seen |= set(np.unique(seg[..., 1]).tolist())
        colour, peer_colour = w.last_frame(), (np.clip(peer.get_picture("Color")[..., :3], 0, 1) * 255).astype(np.uint8)
        assert colour is not None and colour.std() > 5  # a lit picture, not a blank one
        # lit alike: the default pack's specular and image light add little to these rough, matt boxes
        assert np.abs(colour.astype(int) - peer_colour.astype(int)).mean() < 1, place
    assert len(places) >= 10 and len(seen) > 20  # many objects and surfaces were compared


@pytest.mark.sim
@pytest.mark.slow
def test_outside_view_matches_sapien_default_pack_background_included(default_world):
    w = default_world
    spec = w.spec
    w.start_navigation(spec.locations[0].name)
    while w.navigating:
        w.step(0.25)
    p = w.robot_pose()
    position = (p.x - 1.6 * math.cos(p.yaw), p.y - 1.6 * math.sin(p.yaw), 2.0)
    view = w.render_view(position, p.yaw, 0.45, width=480, height=360)
    pose = w._sapien.Pose(list(position), list(CameraPose(position, p.yaw, 0.45).quaternion()))
    pictures = {}
    for name, pack in (("default", ""), ("head", HEAD_SHADER_DIR)):
        cam = add_camera(w.scene, name, 480, 360, math.radians(60.0), 0.05, 50.0, pack)
        cam.entity.set_pose(pose)
        w.scene.update_render()
        cam.take_picture()
        pictures[name] = ((np.clip(cam.get_picture("Color")[..., :3], 0, 1) * 255).astype(np.uint8),
                          cam.get_picture("Segmentation")[..., 1])
        w.scene.remove_camera(cam)
    assert np.array_equal(view, pictures["head"][0])  # render_view is the head pack's picture
    (default, seg), (head, head_seg) = pictures["default"], pictures["head"]
    assert np.array_equal(seg, head_seg)
    background = seg == 0
    assert background.sum() > 50 and (~background).sum() > 0.9 * seg.size
    assert np.abs(default[background].astype(int) - head[background].astype(int)).max() <= 1
    assert np.abs(default.astype(int) - head.astype(int)).mean() < 1


def test_head_pack_in_the_package_has_no_lighting_tables():
    # a raster pass and a composite pass: no deferred, shadow, line or point stage, and no BRDF
    # table or environment map that SAPIEN would compute at the first picture
    names = sorted(p.name for p in HEAD_SHADER_DIR.iterdir())
    assert names == ["composite.vert", "composite0.frag", "gbuffer.frag", "gbuffer.vert"]
    gbuffer = (HEAD_SHADER_DIR / "gbuffer.frag").read_text()
    for target in ("vec4 outLighting;", "vec4 outPosition;", "uvec4 outSegmentation;"):
        assert f"out {target}" in gbuffer
    assert "out vec4 outColor;" in (HEAD_SHADER_DIR / "composite0.frag").read_text()
    for f in HEAD_SHADER_DIR.iterdir():
        text = f.read_text()
        assert "samplerBRDFLUT" not in text and "samplerEnvironment" not in text, f.name
