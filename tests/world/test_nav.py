from __future__ import annotations

import datetime as dt
import math

import pytest

from bt_robot.errors import UnknownNameError
from bt_robot.world import DEFAULT_SCENE, BatteryConfig, ClockConfig, WorldConfig, load_scene, make_world
from bt_robot.world.battery import Battery
from bt_robot.world.clock import SimClock
from bt_robot.world.layout import wall_boxes


def _crosses_wall(a, b, walls) -> bool:
    """Whether segment a-b passes through any wall box's footprint (sampled every 1 cm)."""
    n = max(2, int(math.hypot(b[0] - a[0], b[1] - a[1]) / 0.01) + 1)
    for i in range(n):
        t = i / (n - 1)
        x, y = a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t
        for w in walls:
            if abs(x - w.center[0]) <= w.half[0] and abs(y - w.center[1]) <= w.half[1]:
                return True
    return False


@pytest.fixture(scope="module")
def spec():
    return load_scene(DEFAULT_SCENE)


def test_drives_kitchen_to_bedroom_through_doors_at_bounded_speed(spec):
    cfg = WorldConfig(render=False, max_speed=0.5)
    w = make_world(spec, cfg)
    w.teleport(w.place_pose("kitchen_1"))
    assert w.current_room() == "kitchen_1"
    w.start_navigation("bedroom_1")
    assert w.navigating
    dt_step, prev, steps = 0.2, (w.robot_pose().x, w.robot_pose().y), 0
    while w.navigating:
        w.step(dt_step)
        p = w.robot_pose()
        assert math.hypot(p.x - prev[0], p.y - prev[1]) <= cfg.max_speed * dt_step + 1e-6
        prev = (p.x, p.y)
        steps += 1
        assert steps < 2000
    goal = w.place_pose("bedroom_1")
    p = w.robot_pose()
    assert math.hypot(p.x - goal.x, p.y - goal.y) < 1e-6
    assert w.current_room() == "bedroom_1"
    walls = wall_boxes(spec)
    tr = w.trajectory
    assert len(tr) > 10
    assert not any(_crosses_wall(tr[i], tr[i + 1], walls) for i in range(len(tr) - 1))
    # the check itself can fail: a straight line from kitchen to bedroom goes through a wall
    assert _crosses_wall((2.4, 2.4), (7.0, 6.0), walls)
    rooms = {spec.room_at(x, y).name for x, y in tr if spec.room_at(x, y)}
    assert rooms == {"kitchen_1", "living_room_1", "bedroom_1"}
    assert w.odometer > math.hypot(goal.x - 2.4, goal.y - 2.4)


def test_every_place_is_reachable_and_unknown_place_is_named(spec):
    w = make_world(spec, WorldConfig(render=False))
    names = w.places()
    assert "dock" in names and "kitchen_1" in names and "countertop_1" in names
    assert len(names) == len(spec.rooms) + len(spec.locations) + 1
    start = w.robot_pose()
    for n in names:
        pl = w.place_pose(n)
        assert w.grid.plan((start.x, start.y), (pl.x, pl.y)) is not None, n
    with pytest.raises(UnknownNameError, match="did you mean 'countertop_1'"):
        w.start_navigation("countertop_I")


def test_turning_and_head_pan(spec):
    w = make_world(spec, WorldConfig(render=False, max_turn_rate=1.0))
    y0 = w.robot_pose().yaw
    w.turn_by(math.pi / 2)
    w.step(1.0)
    assert w.navigating  # 1 rad of 1.57 done
    w.step(1.0)
    assert not w.navigating
    assert math.isclose(math.remainder(w.robot_pose().yaw - y0 - math.pi / 2, 2 * math.pi), 0, abs_tol=1e-6)
    w.set_head_pan(5.0)
    assert w.head_pan == pytest.approx(1.3)
    assert math.isclose(w.camera_pose().yaw, w.robot_pose().yaw + 1.3)


def test_battery_drains_with_distance_and_time_and_charges_at_dock():
    b = Battery(BatteryConfig(drain_per_metre=0.01, drain_per_hour=0.1, charge_per_hour=0.5, initial_level=0.5))
    b.update(3600, 0.0, at_dock=False)
    assert b.level == pytest.approx(0.4)
    b.update(0, 10.0, at_dock=False)
    assert b.level == pytest.approx(0.3)
    b.update(1800, 0.0, at_dock=True)
    assert b.level == pytest.approx(0.55) and b.charging
    b.update(36000, 0.0, at_dock=True)
    assert b.level == 1.0 and not b.charging
    b.update(3600 * 100, 0, at_dock=False)
    assert b.level == 0.0 and b.empty


def test_world_battery_and_clock_follow_the_config(spec):
    start = dt.datetime(2026, 3, 1, 21, 30, tzinfo=dt.timezone.utc)
    cfg = WorldConfig(render=False, battery=BatteryConfig(drain_per_metre=0.01, drain_per_hour=0.0, charge_per_hour=1.0),
                      clock=ClockConfig(start=start, night_start_hour=22, night_end_hour=7))
    w = make_world(spec, cfg)
    assert w.at_dock()
    w.start_navigation("kitchen_1")
    while w.navigating:
        w.step(0.5)
    assert not w.at_dock()
    assert w.battery.level == pytest.approx(1.0 - 0.01 * w.odometer)
    assert w.clock.now > start and not w.clock.is_night()
    w.step(3600)
    assert w.clock.is_night()
    w.start_navigation("dock")
    while w.navigating:
        w.step(0.5)
    assert w.at_dock()
    low = w.battery.level
    w.step(60)
    assert w.battery.charging and w.battery.level > low


def test_clock_day_night_and_acceleration():
    c = SimClock(ClockConfig(start=dt.datetime(2026, 1, 1, 6, 0), night_start_hour=22, night_end_hour=7, time_acceleration=60))
    assert c.now.tzinfo is not None and c.is_night()
    c.advance(3600)
    assert not c.is_night() and c.now.hour == 7
    c.advance(15 * 3600)
    assert c.is_night()
    assert c.sim_seconds_for_wall(2.0) == 120.0
    with pytest.raises(ValueError):
        c.advance(-1)


def test_bad_world_config_is_a_user_error(spec):
    from bt_robot.errors import UserError
    from bt_robot.world import NoiseConfig

    with pytest.raises(UserError, match=r"world.noise.miss_rate must be between 0 and 1, got 1.5"):
        make_world(spec, WorldConfig(render=False, noise=NoiseConfig(miss_rate=1.5)))
    with pytest.raises(UnknownNameError, match="robot model"):
        make_world(spec, WorldConfig(render=False, robot="stretch"))


def test_blocked_cells_from_each_box_window_are_the_whole_grid_test(spec):
    """The grid blocks each obstacle's cells from a window around it: the same cells as the test
    over the whole grid, for the scene's obstacles and for rotated boxes, thin ones and boxes
    partly or wholly off the grid."""
    import random

    import numpy as np

    from bt_robot.world.layout import Box
    from bt_robot.world.nav import NavGrid

    grid = NavGrid(spec, 0.3, make_places=False)
    rng = random.Random(7)
    boxes = list(grid.obstacles)
    x0, x1 = grid.x0, grid.x0 + grid.nx * grid.res
    y0, y1 = grid.y0, grid.y0 + grid.ny * grid.res
    for _ in range(300):
        boxes.append(Box("b", "location", (rng.uniform(x0 - 2, x1 + 2), rng.uniform(y0 - 2, y1 + 2), 0.5),
                         (rng.choice([0.001, 0.02, rng.uniform(0.05, 2.0)]), rng.uniform(0.001, 1.5), 0.5),
                         rng.uniform(-math.pi, math.pi), (0.5, 0.5, 0.5)))
    for margin in (0.0, 0.05, 0.3, 0.77):
        for b in boxes:
            got = np.zeros_like(grid.blocked)
            grid._block_near(got, b, margin)
            assert np.array_equal(got, grid._near_box(b, margin)), (b, margin)
