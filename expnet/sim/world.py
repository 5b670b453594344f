"""MuJoCo physics of one scene: wheel commands in, poses and wheel motion out.

The world only reads and steps the simulation (the dm_control "Physics" role); sensors, the
experimenter and the studies are built on top of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from expnet.core.errors import ExpnetError
from expnet.core.state import FIELDS

SCENES = ("open_floor", "arena", "two_objects")
WHEEL_RADIUS = 0.095  # m, pioneer.xml
TRACK = 0.316  # m, distance between the wheels' contact points
AXLE_HEIGHT = 0.095  # m
MARKER = "marker"  # every scene's object; the two-object scene adds "drum"

FRONT = 0.18  # m ahead of the axle: the chassis' front face is at 0.2075, the gripper beyond it
HEAD_ON_COS = math.cos(math.radians(45.0))  # a head-on contact's normal is within 45° of the heading
ACCELERATION = 1.0  # m/s² at the wheel rim: the set-points reach 100 mm/s within one frame

GROUP_WALLS, GROUP_OBJECT = 1, 2  # MJCF geom groups the laser and the break-beam see (the robot is 0)


def scene_path(scene: str) -> Path:
    """The MJCF file of a named scene shipped with expnet."""
    if scene not in SCENES:
        raise ExpnetError(f"unknown scene {scene!r}; expected one of {', '.join(SCENES)}")
    return Path(str(resources.files("expnet.sim") / "assets" / f"{scene}.xml"))


@dataclass(frozen=True)
class Thing:
    """One object of a scene the robot can push: a free body with one geom of the object group.

    Attributes:
        name: the body's (and its geom's) name in the MJCF.
        body, geom: their ids; qpos, qvel: the addresses of its free joint's position and velocity.
        half_height: its centre's height resting upright on the floor, m.
        footprint: the radius of the circle round its centre that holds it on the floor, m.
    """

    name: str
    body: int
    geom: int
    qpos: int
    qvel: int
    half_height: float
    footprint: float

    @classmethod
    def of(cls, model: Any, name: str) -> Thing:
        g = model.geom(name).id
        size, joint = model.geom_size[g], model.joint(f"{name}_root").id
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            half, footprint = float(size[2]), math.hypot(float(size[0]), float(size[1]))
        else:  # an upright cylinder
            half, footprint = float(size[1]), float(size[0])
        return cls(
            name, model.body(name).id, g, int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint]),
            half, footprint,
        )  # fmt: skip


class World:
    """One MuJoCo scene stepped at the control rate with physics substeps.

    Every scene has the blue marker (``MARKER``); the two-object scene has the red drum too. The
    ``marker_…`` methods are the ``object_…`` methods of the marker.

    Args:
        scene: ``"open_floor"`` (studies 1–2), ``"arena"`` (study 3) or ``"two_objects"``.
        control_hz: the robot's frame rate; each ``step`` advances 1/control_hz seconds.
    """

    def __init__(self, scene: str = "open_floor", control_hz: float = 10.0) -> None:
        self.scene = scene
        self.model = mujoco.MjModel.from_xml_path(str(scene_path(scene)))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.substeps = max(1, round(1.0 / (control_hz * m.opt.timestep)))
        self.dt = self.substeps * m.opt.timestep
        self._ramp = ACCELERATION / WHEEL_RADIUS * m.opt.timestep  # rad/s per physics step
        self.robot_body = m.body("pioneer").id
        # the objects: the geoms the break-beam sees, each its own free body of the same name
        objects = [m.geom(g).name for g in range(m.ngeom) if m.geom_group[g] == GROUP_OBJECT]
        self.objects = {name: Thing.of(m, name) for name in objects}
        self.marker_body = self.objects[MARKER].body
        self.marker_geom = self.objects[MARKER].geom
        self._robot_qpos = m.jnt_qposadr[m.joint("pioneer_root").id]
        self._robot_qvel = m.jnt_dofadr[m.joint("pioneer_root").id]
        self._wheel_qpos = np.array([m.jnt_qposadr[m.joint(n).id] for n in ("left_wheel", "right_wheel")])
        self._wheel_act = np.array([m.actuator(n).id for n in ("left_wheel", "right_wheel")])
        self._robot_geoms = np.flatnonzero(np.isin(m.geom_bodyid, self._robot_bodies()))
        self.wheel_travel = np.zeros(2)  # wheel angle change over the last step, rad
        self.reset()

    def _robot_bodies(self) -> NDArray[np.int64]:
        m = self.model
        return np.array([b for b in range(m.nbody) if m.body_rootid[b] == self.robot_body])

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(
        self, robot: tuple[float, float, float] = (0.0, 0.0, 0.0), marker: tuple[float, float] = (0.8, 0.0)
    ) -> None:
        """Put the robot at (x, y, yaw rad) standing still, and the marker upright at (x, y)."""
        mujoco.mj_resetData(self.model, self.data)
        self._target = np.zeros(2)
        x, y, yaw = robot
        q = self.data.qpos
        q[self._robot_qpos : self._robot_qpos + 3] = (x, y, AXLE_HEIGHT)
        q[self._robot_qpos + 3 : self._robot_qpos + 7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        self.set_marker(*marker)

    def set_marker(self, x: float, y: float) -> None:
        """Place the marker upright and at rest at (x, y) on the floor (the experimenter's hand)."""
        self.set_object(MARKER, x, y)

    def set_object(self, name: str, x: float, y: float) -> None:
        """Place object ``name`` upright and at rest at (x, y) on the floor, facing along x."""
        thing = self.objects[name]
        q = self.data.qpos
        q[thing.qpos : thing.qpos + 7] = (x, y, thing.half_height, 1.0, 0.0, 0.0, 0.0)
        self.data.qvel[thing.qvel : thing.qvel + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def anchor(self, name: str, factor: float = 1e4) -> None:
        """Make object ``name`` ``factor`` times heavier (mass and inertia): the robot's push, at most
        its motors' force against the floor's friction, no longer moves it, while every contact
        stays a contact of MuJoCo's own."""
        body = self.objects[name].body
        self.model.body_mass[body] *= factor
        self.model.body_inertia[body] *= factor
        mujoco.mj_setConst(self.model, mujoco.MjData(self.model))  # the constraints' weights; not ``data``

    def command(self, v: float, w: float) -> None:
        """Ask for a body velocity of v mm/s forward and w deg/s to the left.

        Like the Pioneer's own motor controller, the wheel speed set-points then ramp towards it at
        most ``ACCELERATION`` (at the wheel rim), so the wheels do not slip on a sudden change.
        """
        v_m, w_rad = v / 1000.0, math.radians(w)
        left = (v_m - w_rad * TRACK / 2.0) / WHEEL_RADIUS
        right = (v_m + w_rad * TRACK / 2.0) / WHEEL_RADIUS
        self._target = np.array([left, right])

    def step(self) -> None:
        """Advance one control period (``substeps`` physics steps); record the wheels' travel."""
        m, d = self.model, self.data
        before = d.qpos[self._wheel_qpos]  # a copy (fancy indexing)
        ramp, (left, right), (a, b) = self._ramp, self._target.tolist(), self._wheel_act.tolist()
        ctrl = d.ctrl
        for k in range(self.substeps):  # in Python floats: the same IEEE arithmetic as numpy's
            cl, cr = float(ctrl[a]), float(ctrl[b])
            if cl == left and cr == right:  # the set-points have arrived: step the rest at once
                mujoco.mj_step(m, d, self.substeps - k)
                break
            ctrl[a] = cl + min(max(left - cl, -ramp), ramp)
            ctrl[b] = cr + min(max(right - cr, -ramp), ramp)
            mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)  # poses and contacts of the state now, for the sensors
        self.wheel_travel = d.qpos[self._wheel_qpos] - before

    def get_state(self) -> dict[str, Any]:
        """The whole simulation state (MuJoCo's integration state, the wheel set-points and the last
        step's wheel travel) as JSON-ready data."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        physics = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, physics, spec)
        return {
            "physics": physics.tolist(),
            "target": self._target.tolist(),
            "wheel_travel": self.wheel_travel.tolist(),
        }

    def set_state(self, state: Any, where: str = "world") -> None:
        """Restore a ``get_state``; the simulation then continues exactly as it would have."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        size = mujoco.mj_stateSize(self.model, spec)
        FIELDS.keys(state, {"physics", "target", "wheel_travel"}, where)
        physics = np.array(FIELDS.numbers(state["physics"], f"{where}.physics", size))
        target = np.array(FIELDS.numbers(state["target"], f"{where}.target", 2))
        travel = np.array(FIELDS.numbers(state["wheel_travel"], f"{where}.wheel_travel", 2))
        mujoco.mj_setState(self.model, self.data, physics, spec)
        mujoco.mj_forward(self.model, self.data)  # poses and contacts, as after the step that saved it
        self._target, self.wheel_travel = target, travel

    def stop(self, max_seconds: float = 2.0) -> None:
        """Command zero speed and step until the robot stands still (a pause)."""
        self.command(0.0, 0.0)
        for _ in range(max(1, round(max_seconds / self.dt))):
            self.step()
            if np.abs(self.data.qvel[self._robot_qvel : self._robot_qvel + 6]).max() < 1e-3:
                break
        self.wheel_travel[:] = 0.0

    def robot_pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) of the robot in the world, metres and radians."""
        x, y = self.data.qpos[self._robot_qpos : self._robot_qpos + 2]
        x_axis = self.data.xmat[self.robot_body].reshape(3, 3)[:, 0]
        return float(x), float(y), float(math.atan2(x_axis[1], x_axis[0]))

    def marker_position(self) -> NDArray[np.float64]:
        """The marker's centre in the world (x, y, z), metres."""
        return self.object_position(MARKER)

    def object_position(self, name: str) -> NDArray[np.float64]:
        """Object ``name``'s centre in the world (x, y, z), metres."""
        return self.data.xpos[self.objects[name].body].copy()

    def marker_in_robot_frame(self) -> NDArray[np.float64]:
        """The marker's floor position (x forward, y left) relative to the wheel axle, metres."""
        return self.object_in_robot_frame(MARKER)

    def object_in_robot_frame(self, name: str) -> NDArray[np.float64]:
        """Object ``name``'s floor position (x forward, y left) relative to the wheel axle, metres."""
        x, y, yaw = self.robot_pose()
        dx, dy = self.object_position(name)[:2] - (x, y)
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([c * dx + s * dy, -s * dx + c * dy])

    def place_marker_relative(self, forward: float, left: float) -> None:
        """Place the marker at (forward, left) metres in the robot's frame."""
        self.place_object_relative(MARKER, forward, left)

    def place_object_relative(self, name: str, forward: float, left: float) -> None:
        """Place object ``name`` at (forward, left) metres in the robot's frame."""
        x, y, yaw = self.robot_pose()
        c, s = math.cos(yaw), math.sin(yaw)
        self.set_object(name, x + c * forward - s * left, y + s * forward + c * left)

    def marker_contacts_robot(self, front_only: bool = False) -> bool:
        """``object_contacts_robot`` of the marker."""
        return self.object_contacts_robot(MARKER, front_only)

    def object_contacts_robot(self, name: str, front_only: bool = False) -> bool:
        """True when object ``name`` touches any of the robot's geoms (contacts of the last step).

        With ``front_only``, only contacts at the robot's front count (the contact point at least
        ``FRONT`` ahead of the axle: the chassis' front face and the gripper), i.e. front-on collisions.
        """
        d, geom = self.data, self.objects[name].geom
        for i in range(d.ncon):
            g1, g2 = d.contact.geom1[i], d.contact.geom2[i]
            if not (geom in (g1, g2) and (g1 in self._robot_geoms or g2 in self._robot_geoms)):
                continue
            if not front_only:
                return True
            x, y, yaw = self.robot_pose()  # only once a contact needs it
            if (d.contact.pos[i, :2] - (x, y)) @ np.array([math.cos(yaw), math.sin(yaw)]) >= FRONT:
                return True
        return False

    def marker_contact_is_head_on(self) -> bool:
        """Whether a front contact of the marker (``marker_contacts_robot(front_only=True)``) is
        head-on: its contact normal within 45° of the robot's heading, the object met face to face
        (the chassis' front, the paddles' tips or the gap between them), not grazed by a paddle's
        outer face as the robot turns past it. The paper counts "front on" collisions (§4.3)."""
        d, geom = self.data, self.objects[MARKER].geom
        x, y, yaw = self.robot_pose()
        heading = np.array([math.cos(yaw), math.sin(yaw)])
        for i in range(d.ncon):
            g1, g2 = d.contact.geom1[i], d.contact.geom2[i]
            if not (geom in (g1, g2) and (g1 in self._robot_geoms or g2 in self._robot_geoms)):
                continue
            if (d.contact.pos[i, :2] - (x, y)) @ heading < FRONT:
                continue
            normal = d.contact.frame[i, :2]  # the contact frame's first axis is its normal
            length = float(np.hypot(*normal))
            if length > 0 and abs(float(normal @ heading)) / length >= HEAD_ON_COS:
                return True
        return False

    def objects_touch(self) -> bool:
        """True when two objects touch each other (contacts of the last step)."""
        d, geoms = self.data, [t.geom for t in self.objects.values()]
        return any(d.contact.geom1[i] in geoms and d.contact.geom2[i] in geoms for i in range(d.ncon))

    def marker_upright(self) -> bool:
        """True unless the marker has tipped over (its axis more than 30° from vertical)."""
        return bool(self.data.xmat[self.marker_body][8] > math.cos(math.radians(30)))
