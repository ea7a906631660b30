"""Robot models: where the URDFs are, a patched copy SAPIEN can load, and the base geometry.

``example-robot-data`` ships TIAGo Pro (Apache-2.0) and TIAGo (CC BY-NC-ND 3.0) URDFs. SAPIEN
3.0.3 ignores ``package_dir`` when resolving ``package://`` URIs and rejects links with an
invalid inertia, so a patched copy is written to a cache directory at run time (absolute
mesh paths, repaired inertias); the installed package's files are never changed.
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from bt_robot.errors import UnknownNameError, UserError


@dataclass(frozen=True)
class RobotModel:
    """A robot's URDF, base radius, head joints and camera height."""

    name: str
    package: str  # folder under example-robot-data/robots
    urdf: str  # file under <package>/robots
    licence: str
    radius: float  # planning radius of the base, metres
    camera_link: str  # link whose pose carries the head camera
    head_pan_joint: str | None
    head_tilt_joint: str | None
    torso_joint: str | None
    camera_height: float  # head camera height above the floor with the torso at torso_lift
    torso_lift: float = 0.0


MODELS = {
    "tiago_pro": RobotModel("tiago_pro", "tiago_pro_description", "tiago_pro.urdf", "Apache-2.0 (PAL Robotics)",
                            0.33, "head_front_camera_link", "head_1_joint", "head_2_joint", "torso_lift_joint", 1.22, 0.1),
    "tiago": RobotModel("tiago", "tiago_description", "tiago.urdf", "CC BY-NC-ND 3.0 (PAL Robotics)",
                        0.33, "xtion_rgb_frame", "head_1_joint", "head_2_joint", "torso_lift_joint", 1.12, 0.1),
    "none": RobotModel("none", "", "", "-", 0.30, "", None, None, None, 1.2),
}


def robot_model(name: str) -> RobotModel:
    """The robot model called ``name`` (tiago_pro, tiago, none)."""
    if name not in MODELS:
        raise UnknownNameError("robot model", name, MODELS)
    return MODELS[name]


def robots_dir() -> Path:
    """The ``example-robot-data/robots`` folder of the installed package."""
    candidates = [Path(sys.prefix) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"]
    for p in sys.path:
        candidates.append(Path(p) / "cmeel.prefix" / "share" / "example-robot-data" / "robots")
    for c in candidates:
        if c.is_dir():
            return c
    raise UserError("the robot models are missing: the package 'example-robot-data' is not installed "
                    "(run scripts/setup.sh, or `.venv/bin/pip install example-robot-data`), "
                    "or use robot model 'none'")


def cache_dir() -> Path:
    """``$BT_ROBOT_CACHE`` or ``$XDG_CACHE_HOME/bt-robot/urdf`` (~/.cache), else a temp folder."""
    import tempfile

    env = os.environ.get("BT_ROBOT_CACHE")
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    for d in ([Path(env)] if env else []) + [Path(base) / "bt-robot" / "urdf",
                                              Path(tempfile.gettempdir()) / f"bt-robot-urdf-{os.getuid()}"]:
        try:
            d.mkdir(parents=True, exist_ok=True)
            probe = d / ".write-test"
            probe.write_text("")
            probe.unlink()
            return d
        except OSError:
            continue
    raise UserError("no writable cache folder for the patched robot URDF: set BT_ROBOT_CACHE to one")


_PKG = re.compile(r"package://example-robot-data/robots/")


def patched_urdf(model: RobotModel) -> Path:
    """Write (once) and return a copy of the model's URDF that SAPIEN 3.0.3 loads."""
    src = robots_dir() / model.package / "robots" / model.urdf
    if not src.exists():
        raise UserError(f"robot model {model.name!r}: {src} is missing; reinstall example-robot-data")
    text = src.read_text()
    # the copy points at this install's meshes: key it by the install too (several venvs share a cache)
    key = hashlib.sha1((text + "v3" + str(robots_dir())).encode()).hexdigest()[:12]
    out = cache_dir() / f"{model.name}-{key}.urdf"
    if out.exists():
        return out
    text = _PKG.sub(str(robots_dir()) + "/", text)
    root = ET.fromstring(text)
    for link in root.iter("link"):
        _fix_inertia(link)
    tmp = out.with_name(f"{out.name}.{os.getpid()}.tmp")  # several processes may fill the cache at once (a fleet)
    tmp.write_text(ET.tostring(root, encoding="unicode"))
    tmp.replace(out)
    return out


def _fix_inertia(link: ET.Element) -> None:
    """Replace a missing, non-positive or triangle-inequality-violating inertia by a small valid one."""
    inertial = link.find("inertial")
    if inertial is None:
        return
    mass = inertial.find("mass")
    inertia = inertial.find("inertia")
    m = float(mass.get("value", "0")) if mass is not None else 0.0
    if mass is None or m <= 0:
        if mass is None:
            mass = ET.SubElement(inertial, "mass")
        m = 0.01
        mass.set("value", str(m))
    vals = {}
    if inertia is not None:
        vals = {k: float(inertia.get(k, "0")) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    d = [vals.get("ixx", 0.0), vals.get("iyy", 0.0), vals.get("izz", 0.0)]
    if vals:
        import numpy as np

        mat = np.array([[d[0], vals["ixy"], vals["ixz"]], [vals["ixy"], d[1], vals["iyz"]],
                        [vals["ixz"], vals["iyz"], d[2]]])
        eig = np.linalg.eigvalsh(mat)
        if all(eig > 0) and eig[0] + eig[1] >= eig[2] * (1 - 1e-6):
            return
    if inertia is None:
        inertia = ET.SubElement(inertial, "inertia")
    i = max(max(d), 1e-5)
    for k in ("ixx", "iyy", "izz"):
        inertia.set(k, str(i))
    for k in ("ixy", "ixz", "iyz"):
        inertia.set(k, "0")
