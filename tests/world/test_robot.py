from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET

import pytest

from bt_robot.errors import UnknownNameError
from bt_robot.world.robot import _fix_inertia, patched_urdf, robot_model, robots_dir


def test_invalid_inertia_is_replaced_and_valid_one_kept():
    bad = ET.fromstring('<link name="a"><inertial><mass value="1"/>'
                        '<inertia ixx="0.001" iyy="0.001" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    _fix_inertia(bad)
    i = bad.find("inertial/inertia")
    vals = [float(i.get(k)) for k in ("ixx", "iyy", "izz")]
    assert min(vals) > 0 and vals[0] + vals[1] >= vals[2]
    good = ET.fromstring('<link name="b"><inertial><mass value="1"/>'
                         '<inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0.001" ixz="0" iyz="0"/></inertial></link>')
    _fix_inertia(good)
    assert good.find("inertial/inertia").get("ixx") == "0.02"


@pytest.mark.parametrize("name", ["tiago_pro", "tiago"])
def test_patched_urdf_resolves_meshes_without_touching_the_package(name):
    model = robot_model(name)
    src = robots_dir() / model.package / "robots" / model.urdf
    before = hashlib.sha1(src.read_bytes()).hexdigest()
    out = patched_urdf(model)
    assert hashlib.sha1(src.read_bytes()).hexdigest() == before
    text = out.read_text()
    assert "package://" not in text and str(robots_dir()) in text
    root = ET.fromstring(text)
    meshes = [m.get("filename") for m in root.iter("mesh")]
    assert meshes and all(__import__("os").path.exists(m) for m in meshes)


def test_unknown_robot_model():
    with pytest.raises(UnknownNameError, match="tiago_pro"):
        robot_model("tiago-pro")


@pytest.mark.sim
def test_old_tiago_loads_in_sapien():
    from bt_robot.world import SMALL_SCENE, WorldConfig, load_scene, make_world

    w = make_world(load_scene(SMALL_SCENE), WorldConfig(robot="tiago"))
    try:
        assert w.robot is not None and "head_2_joint" in w._joint_index
        w.start_navigation("sofa_1")
        while w.navigating:
            w.step(1.0)
        root = w.robot.get_root_pose()
        assert abs(root.p[0] - w.robot_pose().x) < 1e-4 and abs(root.p[1] - w.robot_pose().y) < 1e-4
    finally:
        w.close()
