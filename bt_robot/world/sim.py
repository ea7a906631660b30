"""The SAPIEN 3 world: static walls and furniture, objects, lights, TIAGo, head camera.

The base is moved kinematically along the planned path (its root link is fixed and posed each
step), objects settle once at build time, and :meth:`SapienWorld.look` renders one frame
(RGB, per-object segmentation, positions) for the detector.
"""

from __future__ import annotations

import gc
import logging
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bt_robot.errors import UserError
from bt_robot.world.api import WorldConfig
from bt_robot.world.base import BaseWorld
from bt_robot.world.detector import Detector, Frame
from bt_robot.world.layout import Box
from bt_robot.world.robot import patched_urdf
from bt_robot.world.scene import SceneSpec

if TYPE_CHECKING:  # pragma: no cover
    import sapien

log = logging.getLogger(__name__)

NO_DEVICE_HELP = (
    "SAPIEN found no Vulkan rendering device. Install a CPU Vulkan driver (Mesa lavapipe >= 24.3: "
    "`sudo apt-get install mesa-vulkan-drivers libvulkan1`, which scripts/setup-system.sh does), "
    "check it with scripts/check-render.sh, or run without rendering (WorldConfig(render=False), "
    "`--no-render` on the commands)."
)


# The cameras' shader pack (bt_robot/world/shaders/head): a raster pass whose Segmentation and
# Position (xyz) pictures equal, bit for bit, those of SAPIEN's default pack, and a composite pass
# that makes Color. The default pack's lighting samples a BRDF look-up table that SAPIEN computes,
# with a compute shader, at the first picture of a process: some 3.5 s of both cores on the CPU
# renderer (Mesa lavapipe), which this pack does not pay. Its Color is lit by the scene's ambient
# and directional lights (no specular, no shadows, no image-based light).
HEAD_SHADER_DIR = Path(__file__).with_name("shaders") / "head"

# Render systems of closed worlds, emptied and kept for the next world.
_FREE_RENDER_SYSTEMS: list[sapien.render.RenderSystem] = []


def new_sapien_scene() -> sapien.Scene:
    """A SAPIEN scene on a reused (or new) render system; UserError without a Vulkan device."""
    import sapien

    rs = None
    try:
        rs = _FREE_RENDER_SYSTEMS.pop() if _FREE_RENDER_SYSTEMS else sapien.render.RenderSystem()
        return sapien.Scene([sapien.physx.PhysxCpuSystem(), rs])
    except RuntimeError as exc:
        if rs is not None:
            _FREE_RENDER_SYSTEMS.append(rs)
        if "rendering device" in str(exc).lower() or "vulkan" in str(exc).lower():
            raise UserError(f"{NO_DEVICE_HELP} (SAPIEN said: {exc})") from None
        raise


def release_sapien_scene(scene: sapien.Scene) -> None:
    """Empty the scene and keep its render system for the next world."""
    for e in list(scene.entities):
        scene.remove_entity(e)
    rs = scene.render_system
    if rs is not None and len(_FREE_RENDER_SYSTEMS) < 2:
        _FREE_RENDER_SYSTEMS.append(rs)


def add_camera(scene: sapien.Scene, name: str, width: int, height: int, fovy: float, near: float, far: float,
               shader_dir: Path | str = "") -> sapien.render.RenderCameraComponent:
    """A camera on an entity of its own, as ``scene.add_camera`` makes it, rendered with the shader
    pack in ``shader_dir`` ("": SAPIEN's, sapien.render.get_camera_shader_dir())."""
    import sapien

    mount = sapien.Entity()
    camera = sapien.render.RenderCameraComponent(width, height, str(shader_dir))
    camera.set_fovy(fovy, compute_x=True)
    camera.near, camera.far = near, far
    mount.add_component(camera)
    scene.add_entity(mount)
    mount.name = camera.name = name
    return camera


def warn_settle_drift(drift: dict[str, float], limit: float = 0.05) -> dict[str, float]:
    """The objects that moved more than ``limit`` metres while settling, logged as a warning."""
    bad = {n: d for n, d in drift.items() if d > limit}
    if bad:
        log.warning("objects moved while settling: %s", bad)
    return bad


def _yaw_q(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


class SapienWorld(BaseWorld):
    """The world simulated and rendered by SAPIEN 3: the detector sees rendered frames."""

    def __init__(self, spec: SceneSpec, config: WorldConfig, detector: Detector | None = None) -> None:
        super().__init__(spec, config, detector)
        import sapien

        self._sapien = sapien
        self.scene = new_sapien_scene()
        self.scene.set_timestep(1 / 100)
        self._build_static()
        self._obj_entities = self._build_objects()
        self._settle()
        self.robot: sapien.physx.PhysxArticulation | None = None  # None: robot model "none"
        self._joint_index: dict[str, int] = {}
        self._robot_bodies: list[sapien.render.RenderBodyComponent] = []  # hidden from the head camera
        self._last_root: tuple[float, float, float] | None = None  # the pose _sync_robot last set
        self._color_pending = False  # the head camera holds a picture whose colour was not fetched
        if self.model.name != "none":
            self._load_robot()
        k = self.intrinsics
        self.camera = add_camera(self.scene, "head_camera", k.width, k.height, k.fovy, 0.05, 25.0, HEAD_SHADER_DIR)
        # entity id -> 1-based index in spec.objects
        self._seg_lut = np.zeros(max([e.per_scene_id for e in self._obj_entities] + [0]) + 2, np.int32)
        for i, e in enumerate(self._obj_entities):
            self._seg_lut[e.per_scene_id] = i + 1
        self._sync_robot()

    # -- building ---------------------------------------------------------------------
    def _box_actor(self, b: Box, static: bool = True, height_bias: float = 0.0) -> sapien.Entity:
        sapien = self._sapien
        builder = self.scene.create_actor_builder()
        mat = sapien.render.RenderMaterial(base_color=[*b.color, 1.0], roughness=0.8)
        builder.add_box_collision(half_size=list(b.half))
        builder.add_box_visual(half_size=list(b.half), material=mat)
        actor = builder.build_static(name=b.name) if static else builder.build(name=b.name)
        actor.set_pose(sapien.Pose([b.center[0], b.center[1], b.center[2] + height_bias], _yaw_q(b.yaw)))
        return actor

    def _build_static(self) -> None:
        sapien = self._sapien
        sc = self.scene
        sc.set_ambient_light([0.45, 0.45, 0.45])
        sc.add_directional_light([0.3, 0.2, -1.0], [0.7, 0.7, 0.65])
        sc.add_directional_light([-0.4, -0.3, -0.6], [0.25, 0.25, 0.3])
        sc.add_ground(0.0, render=False)
        for r in self.spec.rooms:
            x0, y0, x1, y1 = r.rect
            fl = Box(f"floor_{r.name}", "floor", ((x0 + x1) / 2, (y0 + y1) / 2, -0.01), ((x1 - x0) / 2, (y1 - y0) / 2, 0.01), 0.0, r.color)
            builder = sc.create_actor_builder()
            builder.add_box_visual(half_size=list(fl.half), material=sapien.render.RenderMaterial(base_color=[*r.color, 1.0]))
            a = builder.build_static(name=fl.name)
            a.set_pose(sapien.Pose(list(fl.center)))
        self._static = [self._box_actor(b) for b in self.walls + self.furniture]

    def _build_objects(self) -> list:
        sapien = self._sapien
        out = []
        for b in self.object_boxes:
            builder = self.scene.create_actor_builder()
            mat = sapien.render.RenderMaterial(base_color=[*b.color, 1.0], roughness=0.5)
            builder.add_box_collision(half_size=list(b.half), density=300)
            if b.shape == "sphere":
                builder.add_sphere_visual(radius=min(b.half), material=mat)
            elif b.shape == "cylinder":
                q = [math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0]  # x axis -> z axis
                builder.add_cylinder_visual(sapien.Pose(q=q), radius=min(b.half[0], b.half[1]), half_length=b.half[2], material=mat)
            else:
                builder.add_box_visual(half_size=list(b.half), material=mat)
            actor = builder.build(name=b.name)
            actor.set_pose(sapien.Pose(list(b.center), _yaw_q(b.yaw)))
            out.append(actor)
        return out

    def _objects_moved(self) -> None:
        sapien = self._sapien
        for b, e in zip(self.object_boxes, self._obj_entities):
            e.set_pose(sapien.Pose(list(b.center), _yaw_q(b.yaw)))
            body = e.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
            if body is not None:  # put down at rest
                body.set_linear_velocity([0.0, 0.0, 0.0])
                body.set_angular_velocity([0.0, 0.0, 0.0])

    def _settle(self, steps: int = 30) -> None:
        for _ in range(steps):
            self.scene.step()
        self.settle_drift = {}
        for b, e in zip(self.object_boxes, self._obj_entities):
            p = e.get_pose().p
            self.settle_drift[b.name] = float(np.linalg.norm(np.asarray(p) - np.asarray(b.center)))
        warn_settle_drift(self.settle_drift)

    def _load_robot(self) -> None:
        loader = self.scene.create_urdf_loader()
        loader.fix_root_link = True
        path = patched_urdf(self.model)
        try:
            self.robot = loader.load(str(path))
        except Exception as exc:  # noqa: BLE001 - SAPIEN's URDF loader (third-party) documents no error types:
            # whatever it raises on a bad file becomes a UserError naming the model and the file
            raise UserError(f"robot model {self.model.name!r}: SAPIEN could not load {path}: {exc}") from None
        if self.robot is None:
            raise UserError(f"robot model {self.model.name!r}: SAPIEN loaded nothing from {path}")
        names = [j.name for j in self.robot.get_active_joints()]
        self._joint_index = {n: i for i, n in enumerate(names)}
        # The base is posed kinematically; physics must not move or break the robot if someone
        # steps the scene: no gravity, no collisions, stiff joint drives holding the set pose.
        for link in self.robot.get_links():
            link.set_disable_gravity(True)
            for shape in link.get_collision_shapes():
                shape.set_collision_groups([0, 0, 0, 0])
        for j in self.robot.get_active_joints():
            j.set_drive_properties(1e4, 1e2)
        self._robot_bodies = [c for link in self.robot.get_links() for c in link.entity.components
                              if isinstance(c, self._sapien.render.RenderBodyComponent)]

    def _show_robot(self, show: bool) -> None:
        """The head camera skips the robot's own (heavy) meshes: it costs ~5x per frame on the CPU."""
        for c in self._robot_bodies:
            c.visibility = 1.0 if show else 0.0

    def _sync_robot(self) -> None:
        robot = self.robot
        if robot is None:
            return
        sapien = self._sapien
        p = self._pose
        at = (p.x, p.y, p.yaw)
        if at != self._last_root:  # nothing steps the physics: an unchanged pose need not be set again
            robot.set_root_pose(sapien.Pose([p.x, p.y, 0.0], _yaw_q(p.yaw)))
            self._last_root = at
        head = (self.head_pan, self.head_tilt)
        if head == getattr(self, "_last_head", None):
            return
        self._last_head = head
        q = robot.get_qpos()
        m = self.model
        if m.head_pan_joint in self._joint_index:
            q[self._joint_index[m.head_pan_joint]] = self.head_pan
        if m.torso_joint in self._joint_index:
            q[self._joint_index[m.torso_joint]] = m.torso_lift
        if m.head_tilt_joint in self._joint_index:
            q[self._joint_index[m.head_tilt_joint]] = -self.head_tilt
        robot.set_qpos(q)
        robot.set_qvel(np.zeros_like(q))
        for j, v in zip(robot.get_active_joints(), q):
            j.set_drive_target(float(v))

    # -- seeing -----------------------------------------------------------------------
    def _capture(self) -> Frame:
        if self.scene is None:
            raise UserError("this world is closed: build a new one with make_world()")
        sapien = self._sapien
        cam = self.camera_pose()
        self.camera.entity.set_pose(sapien.Pose(list(cam.position), list(cam.quaternion())))
        self._show_robot(False)
        self.scene.update_render()
        self.camera.take_picture()
        self._show_robot(True)
        seg = self.camera.get_picture("Segmentation")[..., 1].astype(np.int64)
        seg = np.where(seg < len(self._seg_lut), seg, 0)
        ids = self._seg_lut[seg]
        pos = self.camera.get_picture("Position")
        model = self.camera.get_model_matrix()
        pts = pos[..., :3] @ model[:3, :3].T + model[:3, 3]
        # the colour image only when it is read: by a detector that says it reads it, or by
        # last_frame() (the live page's camera, snapshots), from the picture this capture took
        self._frame, self._color_pending = None, True
        rgb = self.last_frame() if getattr(self.detector, "reads_rgb", False) else None
        k = self.intrinsics
        return Frame(k.width, k.height, rgb=rgb, instance_ids=ids, points=pts.astype(np.float32))

    def last_frame(self) -> np.ndarray | None:
        """The last look's RGB frame (None before the first look), fetched from the head camera's
        picture at the first call after the look (no later look took another)."""
        if self._color_pending and self.camera is not None:
            rgba = self.camera.get_picture("Color")
            self._frame = (np.clip(rgba[..., :3], 0, 1) * 255).astype(np.uint8)
            self._color_pending = False
        return self._frame

    def render_view(self, position: tuple[float, float, float], yaw: float, pitch: float,
                    width: int = 640, height: int = 480, fovy_deg: float = 60.0) -> np.ndarray:
        """An RGB image from an extra camera (snapshots), with the head camera's shader pack."""
        from bt_robot.world.camera import CameraPose

        sapien = self._sapien
        cam = add_camera(self.scene, "extra", width, height, math.radians(fovy_deg), 0.05, 50.0, HEAD_SHADER_DIR)
        cp = CameraPose(position, yaw, pitch)
        cam.entity.set_pose(sapien.Pose(list(position), list(cp.quaternion())))
        self.scene.update_render()
        cam.take_picture()
        img = (np.clip(cam.get_picture("Color")[..., :3], 0, 1) * 255).astype(np.uint8)
        self.scene.remove_camera(cam)
        return img

    def close(self) -> None:
        """Free the SAPIEN scene, keeping its render system for the next world."""
        if self.closed:
            return
        self.closed = True
        if getattr(self, "grid", None) is not None:  # the paths it searched, to the path cache (world.nav)
            self.grid.save_paths()
        self.camera = None
        self.robot = None
        self._obj_entities = []
        self._static = []
        self._robot_bodies = []
        scene, self.scene = self.scene, None
        if scene is not None:
            release_sapien_scene(scene)
        gc.collect()
