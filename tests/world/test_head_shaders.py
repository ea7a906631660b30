"""The head camera's shader pack (bt_robot/world/shaders/head) gives the detector's pictures,
Segmentation and Position, bit for bit as SAPIEN's default pack does, and a lit colour image."""

from __future__ import annotations

import numpy as np
import pytest

from bt_robot.world import DEFAULT_SCENE, NoiseConfig, WorldConfig, load_scene, make_world
from bt_robot.world.sim import HEAD_SHADER_DIR, add_camera


@pytest.mark.sim
@pytest.mark.slow
def test_head_pack_segmentation_and_position_equal_sapien_default_pack():
    spec = load_scene(DEFAULT_SCENE)
    w = make_world(spec, WorldConfig(noise=NoiseConfig.none()))
    try:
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
    finally:
        w.close()


def test_head_pack_is_a_one_pass_pack_in_the_package():
    # one raster pass: no deferred lighting, composite or shadow stages to build at the first look
    names = sorted(p.name for p in HEAD_SHADER_DIR.iterdir())
    assert names == ["gbuffer.frag", "gbuffer.vert"]
    frag = (HEAD_SHADER_DIR / "gbuffer.frag").read_text()
    for target in ("outColor", "outPosition", "outSegmentation"):
        assert f"out vec4 {target};" in frag or f"out uvec4 {target};" in frag
