"""The cell in Foxglove's 3-D terms: link frames, joint states and scene entities, in metres.

How this works: one `RobotScene` per robot of the cell. Its frames are the URDF's links, named after them (a cell
with several robots whose link names clash gets `<robot>/<link>`), under one `cell` frame: `cell -> root link`
is the robot's base from cell.yaml, and every other link hangs off its URDF parent link with the transform
pinocchio's forward kinematics gives for a configuration (API units in: deg / mm). The geometry drawn is the
collision geometry the checker tests (cell.yaml `capsules: true` makes URDF cylinders capsules: a cylinder and
two spheres here); meshes are embedded as ModelPrimitive data (the file's bytes), so an export opens offline.
Obstacles and session boxes are entities in the `cell` frame.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    FrameTransforms,
    JointState,
    JointStates,
    KeyValuePair,
    ModelPrimitive,
    Pose,
    Quaternion,
    SceneEntity,
    SpherePrimitive,
    Vector3,
)

from analyzer.cell import Cell, JointKind, Obstacle, RobotModel, Shape
from analyzer.foxglove.topics import timestamp

CELL_FRAME = "cell"
MM = 1000.0
ROBOT_COLOR = Color(r=1.0, g=0.6, b=0.15, a=1.0)
GHOST_COLOR = Color(r=0.2, g=0.85, b=0.35, a=0.3)
OBSTACLE_COLOR = Color(r=0.6, g=0.62, b=0.66, a=0.85)
BOX_COLOR = Color(r=0.3, g=0.5, b=0.95, a=0.6)
CONTACT_COLOR = Color(r=1.0, g=0.0, b=0.0, a=1.0)
CLEARANCE_COLOR = Color(r=1.0, g=0.25, b=0.25, a=0.8)
MEDIA_TYPES = {".stl": "model/stl", ".obj": "model/obj", ".dae": "model/vnd.collada+xml",
               ".glb": "model/gltf-binary", ".gltf": "model/gltf+json"}


def pose(m: np.ndarray, scale: float = 1.0) -> Pose:
    """A 4x4 transform (translation divided by `scale`: 1000 for mm) as a foxglove Pose in metres."""
    x, y, z, w = (float(v) for v in pin.Quaternion(np.asarray(m[:3, :3], dtype=float)).coeffs())
    t = m[:3, 3] / scale
    return Pose(position=Vector3(x=float(t[0]), y=float(t[1]), z=float(t[2])),
                orientation=Quaternion(x=x, y=y, z=z, w=w))


def _vec(a: Sequence[float] | np.ndarray) -> Vector3:
    return Vector3(x=float(a[0]), y=float(a[1]), z=float(a[2]))


@dataclass(slots=True)
class _Prims:
    cubes: list[CubePrimitive]
    spheres: list[SpherePrimitive]
    cylinders: list[CylinderPrimitive]
    models: list[ModelPrimitive]

    def entity(self, frame: str, id: str, time_ns: int, frame_locked: bool = False,
               metadata: list[KeyValuePair] | None = None) -> SceneEntity:
        return SceneEntity(timestamp=timestamp(time_ns), frame_id=frame, id=id, frame_locked=frame_locked,
                           cubes=self.cubes, spheres=self.spheres, cylinders=self.cylinders, models=self.models,
                           metadata=metadata or [])


def _geometry_prims(geom: coal.CollisionGeometry, m: np.ndarray, color: Color, mesh: Path | None,
                    mesh_scale: Sequence[float], out: _Prims) -> None:
    """One coal geometry placed at `m` (4x4, metres) into primitives."""
    if isinstance(geom, coal.Box):
        out.cubes.append(CubePrimitive(pose=pose(m), size=_vec(2.0 * np.asarray(geom.halfSide)), color=color))
    elif isinstance(geom, coal.Sphere):
        d = 2.0 * geom.radius
        out.spheres.append(SpherePrimitive(pose=pose(m), size=_vec((d, d, d)), color=color))
    elif isinstance(geom, coal.Capsule | coal.Cylinder):
        d, h = 2.0 * geom.radius, 2.0 * geom.halfLength
        out.cylinders.append(CylinderPrimitive(pose=pose(m), size=_vec((d, d, h)), bottom_scale=1.0, top_scale=1.0,
                                               color=color))
        if isinstance(geom, coal.Capsule):
            for s in (-1.0, 1.0):
                end = m.copy()
                end[:3, 3] = m[:3, 3] + m[:3, :3] @ np.array([0.0, 0.0, s * geom.halfLength])
                out.spheres.append(SpherePrimitive(pose=pose(end), size=_vec((d, d, d)), color=color))
    elif mesh is not None and mesh.is_file():
        out.models.append(ModelPrimitive(pose=pose(m), scale=_vec(mesh_scale), color=color, override_color=True,
                                         media_type=MEDIA_TYPES.get(mesh.suffix.lower(), "model/stl"),
                                         data=mesh.read_bytes()))


def obstacle_prims(o: Obstacle, color: Color = OBSTACLE_COLOR) -> _Prims:
    """A cell obstacle (pose in the cell frame, mm) as primitives in the cell frame."""
    out = _Prims([], [], [], [])
    m = np.asarray(o.pose, dtype=float).copy()
    m[:3, 3] /= MM
    s = [v / MM for v in o.size_mm]
    if o.shape is Shape.BOX:
        out.cubes.append(CubePrimitive(pose=pose(m), size=_vec(s), color=color))
    elif o.shape is Shape.SPHERE:
        out.spheres.append(SpherePrimitive(pose=pose(m), size=_vec([2 * s[0]] * 3), color=color))
    elif o.shape is Shape.CYLINDER:
        out.cylinders.append(CylinderPrimitive(pose=pose(m), size=_vec((2 * s[0], 2 * s[0], s[1])), bottom_scale=1.0,
                                               top_scale=1.0, color=color))
    elif o.mesh is not None:
        k = o.scale / MM
        out.models.append(ModelPrimitive(pose=pose(m), scale=_vec((k, k, k)), color=color, override_color=True,
                                         media_type=MEDIA_TYPES.get(o.mesh.suffix.lower(), "model/stl"),
                                         data=o.mesh.read_bytes()))
    return out


def box_entity(name: str, size_mm: np.ndarray, pose_mm: np.ndarray, time_ns: int, session: bool) -> SceneEntity:
    m = np.asarray(pose_mm, dtype=float).copy()
    m[:3, 3] /= MM
    prims = _Prims([CubePrimitive(pose=pose(m), size=_vec(np.asarray(size_mm, dtype=float) / MM),
                                  color=BOX_COLOR if session else OBSTACLE_COLOR)], [], [], [])
    return prims.entity(CELL_FRAME, f"box/{name}", time_ns, metadata=[
        KeyValuePair(key="box", value=name), KeyValuePair(key="source", value="session" if session else "cell")])


def frame_names(cell: Cell) -> dict[str, dict[str, str]]:
    """robot -> URDF link -> frame name: the link's own name unless two robots share it (then robot/link)."""
    links = {name: _urdf_links(r.urdf)[0] for name, r in cell.robots.items()}
    seen: dict[str, int] = {}
    for ls in links.values():
        for link in ls:
            seen[link] = seen.get(link, 0) + 1
    return {name: {link: (link if seen[link] == 1 and link != CELL_FRAME else f"{name}/{link}") for link in ls}
            for name, ls in links.items()}


def _urdf_links(urdf: Path) -> tuple[list[str], dict[str, str]]:
    """The URDF's links in file order and child link -> parent link."""
    root = ET.parse(urdf).getroot()
    links = [el.get("name", "") for el in root.iterfind("./link")]
    parent = {}
    for j in root.iterfind("./joint"):
        p, c = j.find("parent"), j.find("child")
        if p is not None and c is not None:
            parent[c.get("link", "")] = p.get("link", "")
    return links, parent


class RobotScene:
    """Frames, joint states and geometry of one robot."""

    def __init__(self, name: str, robot: RobotModel, frames: dict[str, str]) -> None:
        self.name = name
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.frames = frames
        links, parent = _urdf_links(robot.urdf)
        fid = {}
        for link in links:
            if robot.model.existFrame(link, pin.FrameType.BODY):
                fid[link] = robot.model.getFrameId(link, pin.FrameType.BODY)
        self._fid = fid
        roots = [link for link in links if link not in parent and link in fid]
        self.root = roots[0] if roots else links[0]
        self._edges = [(parent[c], c) for c in links if c in parent and c in fid and parent[c] in fid]
        bq = pin.Quaternion(np.asarray(robot.base[:3, :3], dtype=float)).coeffs()
        bt = robot.base[:3, 3] / MM
        self._base = (Vector3(x=float(bt[0]), y=float(bt[1]), z=float(bt[2])),
                      Quaternion(x=float(bq[0]), y=float(bq[1]), z=float(bq[2]), w=float(bq[3])))
        self.urdf_text = robot.urdf.read_text(encoding="utf-8", errors="replace")
        # geometry per link frame, and each geometry's placement in its link frame (metres)
        self._geoms: list[tuple[str, np.ndarray, pin.GeometryObject]] = []
        for g in robot.collision_model.geometryObjects:
            f = robot.model.frames[g.parentFrame]
            if f.name not in fid:  # geometry on a frame that is not a URDF link (not made by buildGeomFromUrdf)
                continue
            link = str(f.name)
            m = (f.placement.inverse() * g.placement).homogeneous
            self._geoms.append((link, np.asarray(m), g))

    # --- kinematics ------------------------------------------------------------------------------------
    def _fk(self, config: np.ndarray) -> None:
        pin.framesForwardKinematics(self.model, self.data, self.robot.to_q(config))

    def transforms(self, config: np.ndarray | None, time_ns: int) -> FrameTransforms:
        """cell -> root, and every link from its URDF parent at `config` (None: the base only)."""
        ts = timestamp(time_ns)
        out = [FrameTransform(timestamp=ts, parent_frame_id=CELL_FRAME, child_frame_id=self.frames[self.root],
                              translation=self._base[0], rotation=self._base[1])]
        if config is not None:
            self._fk(config)
            omf = self.data.oMf
            for p, c in self._edges:
                rel = omf[self._fid[p]].actInv(omf[self._fid[c]])
                x, y, z, w = (float(v) for v in pin.Quaternion(rel.rotation).coeffs())
                t = rel.translation
                out.append(FrameTransform(timestamp=ts, parent_frame_id=self.frames[p], child_frame_id=self.frames[c],
                                          translation=Vector3(x=float(t[0]), y=float(t[1]), z=float(t[2])),
                                          rotation=Quaternion(x=x, y=y, z=z, w=w)))
        return FrameTransforms(transforms=out)

    def joint_states(self, config: np.ndarray, time_ns: int) -> JointStates:
        r = self.robot
        joints = [JointState(name=n, position=float(v) / MM if k is JointKind.PRISMATIC else float(np.deg2rad(v)))
                  for n, k, v in zip(r.joint_names, r.kinds, config, strict=True)]
        return JointStates(timestamp=timestamp(time_ns), joints=joints)

    # --- geometry --------------------------------------------------------------------------------------
    def link_entities(self, time_ns: int) -> list[SceneEntity]:
        """The robot's links, each locked to its own frame (drawn wherever the transforms put it)."""
        by_link: dict[str, _Prims] = {}
        for link, m, g in self._geoms:
            prims = by_link.setdefault(link, _Prims([], [], [], []))
            _geometry_prims(g.geometry, m, ROBOT_COLOR, _mesh_path(g), tuple(g.meshScale), prims)
        return [p.entity(self.frames[link], f"{self.name}/{link}", time_ns, frame_locked=True,
                         metadata=[KeyValuePair(key="robot", value=self.name), KeyValuePair(key="link", value=link)])
                for link, p in by_link.items()]

    def ghost(self, config: np.ndarray, time_ns: int, label: str) -> SceneEntity:
        """The whole robot at `config` in the cell frame: a planned target drawn as a translucent pose."""
        self._fk(config)
        base = self.robot.base.copy()
        base[:3, 3] /= MM
        prims = _Prims([], [], [], [])
        for link, m, g in self._geoms:
            world = base @ self.data.oMf[self._fid[link]].homogeneous @ m
            _geometry_prims(g.geometry, world, GHOST_COLOR, _mesh_path(g), tuple(g.meshScale), prims)
        return prims.entity(CELL_FRAME, f"{self.name}/target", time_ns, metadata=[
            KeyValuePair(key="robot", value=self.name), KeyValuePair(key="move", value=label),
            KeyValuePair(key="target", value="[" + ", ".join(f"{float(v):.2f}" for v in config) + "]")])


def _mesh_path(g: pin.GeometryObject) -> Path | None:
    p = getattr(g, "meshPath", "") or ""
    return Path(p) if p and Path(p).is_file() else None


def marker(point_mm: np.ndarray, id: str, time_ns: int, contact: bool, metadata: Iterable[tuple[str, str]],
           diameter_mm: float = 30.0) -> SceneEntity:
    """A sphere in the cell frame at a contact (collision) or a closest approach (clearance violation)."""
    d = diameter_mm / MM
    m = np.eye(4)
    m[:3, 3] = np.asarray(point_mm, dtype=float) / MM
    prims = _Prims([], [SpherePrimitive(pose=pose(m), size=_vec((d, d, d)),
                                        color=CONTACT_COLOR if contact else CLEARANCE_COLOR)], [], [])
    return prims.entity(CELL_FRAME, id, time_ns, metadata=[KeyValuePair(key=k, value=v) for k, v in metadata])
