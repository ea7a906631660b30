"""The rendered world fetches the colour image only when it is read, and it is the look's image."""

from __future__ import annotations

import numpy as np
import pytest

from bt_robot.world import NoiseConfig, WorldConfig, load_scene, make_world
from bt_robot.world.detector import NoisyDetector
from bt_robot.world.scene import resolve_scene


class ReadsRgb(NoisyDetector):
    reads_rgb = True

    def detect(self, frame):
        self.seen = frame.rgb
        return super().detect(frame)


@pytest.mark.sim
@pytest.mark.slow
def test_colour_is_fetched_only_when_read_and_is_the_looks_picture():
    spec = load_scene(resolve_scene("small"))
    w = make_world(spec, WorldConfig(noise=NoiseConfig.none()))
    try:
        place = next(p for p, pl in w.grid.places.items() if pl.kind == "location")
        w.teleport(w.place_pose(place))
        dets = w.look()
        assert w._color_pending  # nobody read it yet
        eager = (np.clip(w.camera.get_picture("Color")[..., :3], 0, 1) * 255).astype(np.uint8)
        # the world changes after the look (the robot turns, the scene is updated): the lazy frame
        # is still the one the look took
        w.set_head_pan(0.9)
        w.scene.update_render()
        lazy = w.last_frame()
        assert lazy is not None and lazy.dtype == np.uint8 and lazy.std() > 5
        assert np.array_equal(lazy, eager) and not w._color_pending
        assert w.last_frame() is lazy  # fetched once
        # a detector that reads the colour gets it in the frame, the same picture
        w.detector = ReadsRgb(spec, w.config.noise, w.config.seed)
        w.set_head_pan(0.0)
        assert [d.instance for d in w.look()] == [d.instance for d in dets]
        assert w.detector.seen is not None and np.array_equal(w.detector.seen, w.last_frame())
    finally:
        w.close()
