"""cell.yaml -> Cell: validation with one-line errors, URDF loading, the SRDF-like self-collision list.

How this works: ``load_cell`` reads the YAML, walks it key by key (every problem becomes a ``CellError``
naming the file and the key path, never a traceback), checks the URDF's joints and mesh files itself before
handing the URDF to pinocchio, then builds one ``RobotModel`` per robot. The format is documented in
docs/cell-format.md; keep the two in step.
"""

from __future__ import annotations

import difflib
import importlib.resources
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import coal
import numpy as np
import pinocchio as pin
import yaml

from .collision import CollisionChecker
from .errors import CellError
from .geometry import Obstacle, Shape
from .packages import MeshNotFound, MeshResolver, urdf_with_resolved_meshes
from .robot import JointKind, RobotModel
from .spatial import matrix_mm_to_se3, xyzrpy_to_matrix

UNITS_NOTE = "lengths mm, angles deg (joint values: deg revolute, mm prismatic; velocities per second)"


@dataclass(frozen=True)
class SafetySettings:
    clearance_margin_mm: float = 10.0  # below this a configuration is "too close" (RP403)
    joint_tolerance: float = 0.1  # deg (revolute) / mm (prismatic): reported vs expected configuration
    tcp_tolerance_mm: float = 1.0  # reported vs FK TCP position
    tcp_angle_tolerance_deg: float = 0.5  # reported vs FK TCP orientation
    joint_resolution_deg: float = 1.0  # max joint step between samples of a joint move
    linear_resolution_mm: float = 5.0  # max TCP step between samples of a linear move
    self_collision: bool = True


@dataclass(frozen=True, eq=False)
class Cell:
    path: Path
    robots: Mapping[str, RobotModel]
    obstacles: tuple[Obstacle, ...]
    safety: SafetySettings
    units: str = UNITS_NOTE
    files: tuple[Path, ...] = ()  # every file the model was read from: cell.yaml first, URDFs, meshes
    # One line each: values that load but look like a unit mistake (metres for mm, radians for degrees). The
    # commands print them; a cell in metres would never collide and targets in radians miss by 100 degrees.
    warnings: tuple[str, ...] = ()

    def robot(self, name: str) -> RobotModel:
        try:
            return self.robots[name]
        except KeyError:
            raise KeyError(f"{self.path.name}: no robot {name!r} (cell has {', '.join(self.robots)})") from None

    def checker(self, robot: str, threads: int = 2) -> CollisionChecker:
        """A fresh CollisionChecker for one robot with the cell's obstacles and clearance margin."""
        return CollisionChecker(
            self.robot(robot), self.obstacles, horizon_mm=self.safety.clearance_margin_mm, threads=threads
        )


def demo_cell_path() -> Path:
    """The demo cell shipped as package data (works from a checkout and from an installed wheel)."""
    ref = importlib.resources.files("analyzer") / "data" / "cells" / "demo" / "cell.yaml"
    return Path(str(ref))


def load_cell(path: Path | str | None = None) -> Cell:
    """Load and validate a cell.yaml (None: the demo cell). Raises CellError with a one-line message."""
    p = demo_cell_path() if path is None else Path(path)
    return _Loader(p).load()


# --- loader ------------------------------------------------------------------------------------------------
_ROBOT_KEYS = {"urdf", "package_dirs", "capsules", "base", "flange", "tcp", "joints", "limits", "velocity",
               "disable_collisions", "targets"}
_SAFETY_KEYS = {"clearance_margin": "clearance_margin_mm", "joint_tolerance": "joint_tolerance",
                "tcp_tolerance": "tcp_tolerance_mm", "tcp_angle_tolerance": "tcp_angle_tolerance_deg",
                "joint_resolution": "joint_resolution_deg", "linear_resolution": "linear_resolution_mm",
                "self_collision": "self_collision"}
_METRE_LIKE_MM = 10.0  # no obstacle, base or tool offset in a robot cell is under 1 cm in every direction


def _did_you_mean(word: str, choices: Iterable[str]) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


_SHAPE_KEYS = {Shape.BOX: {"size"}, Shape.CYLINDER: {"radius", "length"}, Shape.SPHERE: {"radius"},
               Shape.MESH: {"file", "scale"}}


class _Loader:
    def __init__(self, path: Path) -> None:
        self.path = path
        self.file = path.name
        self.files: list[Path] = [path.resolve()]
        self.dir = path.parent
        self.warnings: list[str] = []

    def warn(self, key: str, problem: str) -> None:
        self.warnings.append(f"{self.file}: {key}: {problem}")

    def lengths(self, key: str, values: Sequence[float] | np.ndarray) -> None:
        """Warn when lengths that should be millimetres look like metres: every one below 10 mm, one not 0."""
        v = np.abs(np.asarray(values, dtype=float))
        if v.size and 0 < v.max() < _METRE_LIKE_MM:
            shown = ", ".join(f"{x:g}" for x in values)
            mm = ", ".join(f"{x * 1000:g}" for x in values)
            self.warn(key, f"[{shown}] looks like metres; cell.yaml lengths are millimetres (did you mean [{mm}]?)")

    def angles(self, key: str, values: np.ndarray, revolute: np.ndarray) -> None:
        """Warn when revolute joint values that should be degrees look like radians: all within ±2π, one with a
        fraction and above 0.1 (a configuration in degrees that close to zero is rare; in radians it is usual)."""
        v = np.asarray(values, dtype=float)[revolute]
        if not v.size:
            return
        a = np.abs(v)
        if a.max() <= 2 * np.pi + 1e-6 and a.max() > 0.1 and bool((np.abs(v - np.round(v)) > 1e-6).any()):
            shown = ", ".join(f"{x:g}" for x in values)
            deg = ", ".join(f"{np.degrees(x):.4g}" if r else f"{x:g}" for x, r in zip(values, revolute, strict=True))
            self.warn(key, f"[{shown}] looks like radians; joint values in cell.yaml are degrees "
                      f"(did you mean [{deg}]?)")

    def err(self, key: str, problem: str) -> CellError:
        return CellError(self.file, key, problem)

    # small typed readers ---------------------------------------------------------------------------------
    def mapping(self, v: Any, key: str, allowed: set[str] | None = None) -> dict[str, Any]:
        if not isinstance(v, dict):
            raise self.err(key, f"expected a mapping, got {type(v).__name__}")
        for k in v:
            if not isinstance(k, str):
                raise self.err(key, f"key {k!r} is not a string")
            if allowed is not None and k not in allowed:
                raise self.err(f"{key}.{k}" if key else k,
                               f"unknown key{_did_you_mean(k, allowed)} (expected one of {', '.join(sorted(allowed))})")
        return v

    def number(self, v: Any, key: str, positive: bool = False) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.err(key, f"expected a number, got {v!r}")
        if positive and not v > 0:
            raise self.err(key, f"must be > 0, got {v!r}")
        return float(v)

    def numbers(self, v: Any, key: str, n: int | None = None) -> np.ndarray:
        if not isinstance(v, list):
            raise self.err(key, f"expected a list of numbers, got {v!r}")
        if n is not None and len(v) != n:
            raise self.err(key, f"expected {n} values, got {len(v)}")
        return np.array([self.number(x, f"{key}[{i}]") for i, x in enumerate(v)], dtype=float)

    def pose(self, v: Any, key: str) -> np.ndarray:
        return xyzrpy_to_matrix(self.numbers(v, key, 6))

    def existing_file(self, v: Any, key: str, base: Path) -> Path:
        if not isinstance(v, str) or not v:
            raise self.err(key, f"expected a file name, got {v!r}")
        f = (base / v).resolve()
        if not f.is_file():
            raise self.err(key, f"file not found: {v} (looked in {base})")
        self.files.append(f)
        return f

    # document --------------------------------------------------------------------------------------------
    def load(self) -> Cell:
        try:
            text = self.path.read_text(encoding="utf-8")
        except OSError as e:
            raise CellError(str(self.path), "", f"cannot read: {e.strerror or e}") from None
        try:
            doc = yaml.safe_load(text)
        except yaml.YAMLError as e:
            mark = getattr(e, "problem_mark", None)
            where = f"line {mark.line + 1}" if mark is not None else ""
            raise CellError(self.file, where, f"not valid YAML: {getattr(e, 'problem', e)}") from None
        doc = self.mapping(doc, "", {"format", "units", "robots", "obstacles", "safety"})
        self.units(doc.get("units"))
        safety = self.safety(doc.get("safety", {}))
        obstacles = tuple(self.obstacle(n, v) for n, v in self.mapping(doc.get("obstacles", {}), "obstacles").items())
        robots_doc = self.mapping(doc.get("robots"), "robots")
        if not robots_doc:
            raise self.err("robots", "at least one robot is required")
        robots = {name: self.robot(name, v, safety) for name, v in robots_doc.items()}
        return Cell(self.path, robots, obstacles, safety, files=tuple(dict.fromkeys(self.files)),
                    warnings=tuple(self.warnings))

    def units(self, v: Any) -> None:
        if v is None:
            raise self.err("units", "required: units: {length: mm, angle: deg}")
        u = self.mapping(v, "units", {"length", "angle"})
        if u.get("length") != "mm":
            raise self.err("units.length", f"only mm is supported, got {u.get('length')!r}")
        if u.get("angle") != "deg":
            raise self.err("units.angle", f"only deg is supported, got {u.get('angle')!r}")

    def safety(self, v: Any) -> SafetySettings:
        s = self.mapping(v, "safety", set(_SAFETY_KEYS))
        kwargs: dict[str, Any] = {}
        for key, attr in _SAFETY_KEYS.items():
            if key not in s:
                continue
            if attr == "self_collision":
                if not isinstance(s[key], bool):
                    raise self.err(f"safety.{key}", f"expected true or false, got {s[key]!r}")
                kwargs[attr] = s[key]
            else:
                kwargs[attr] = self.number(s[key], f"safety.{key}", positive=key != "clearance_margin")
                if kwargs[attr] < 0:
                    raise self.err(f"safety.{key}", "must be >= 0")
        return SafetySettings(**kwargs)

    def obstacle(self, name: str, v: Any) -> Obstacle:
        key = f"obstacles.{name}"
        o = self.mapping(v, key)
        try:
            shape = Shape(o.get("shape"))
        except ValueError:
            raise self.err(f"{key}.shape", f"expected box, cylinder, sphere or mesh, got {o.get('shape')!r}") from None
        self.mapping(o, key, {"shape", "pose", *_SHAPE_KEYS[shape]})
        pose = self.pose(o.get("pose", [0, 0, 0, 0, 0, 0]), f"{key}.pose")
        self.lengths(f"{key}.pose (x, y, z)", pose[:3, 3])
        if shape is Shape.BOX:
            size = self.numbers(o.get("size"), f"{key}.size", 3)
            if (size <= 0).any():
                raise self.err(f"{key}.size", "edge lengths must be > 0")
            self.lengths(f"{key}.size", size)
            return Obstacle(name, shape, tuple(size), pose)
        if shape is Shape.CYLINDER:
            r = self.number(o.get("radius"), f"{key}.radius", positive=True)
            length = self.number(o.get("length"), f"{key}.length", positive=True)
            self.lengths(f"{key}.radius/length", [r, length])
            return Obstacle(name, shape, (r, length), pose)
        if shape is Shape.SPHERE:
            radius = self.number(o.get("radius"), f"{key}.radius", positive=True)
            self.lengths(f"{key}.radius", [radius])
            return Obstacle(name, shape, (radius,), pose)
        mesh = self.existing_file(o.get("file"), f"{key}.file", self.dir)
        scale = self.number(o.get("scale", 1.0), f"{key}.scale", positive=True)
        obs = Obstacle(name, shape, (), pose, mesh, scale)
        try:
            obs.make_geometry()
        except Exception as e:  # coal/assimp report unreadable meshes in many ways
            raise self.err(f"{key}.file", f"cannot read mesh {mesh.name}: {e}") from None
        return obs

    # robots ----------------------------------------------------------------------------------------------
    def robot(self, name: str, v: Any, safety: SafetySettings) -> RobotModel:
        key = f"robots.{name}"
        r = self.mapping(v, key, _ROBOT_KEYS)
        urdf = self.existing_file(r.get("urdf"), f"{key}.urdf", self.dir)
        pkg_dirs: list[str] = []
        given = r.get("package_dirs", [])
        if not isinstance(given, list):
            raise self.err(f"{key}.package_dirs", f"expected a list of directories, got {given!r}")
        for i, d in enumerate(given):
            if not isinstance(d, str):
                raise self.err(f"{key}.package_dirs[{i}]", f"expected a directory, got {d!r}")
            pkg_dirs.append(str((self.dir / d).resolve()))
        urdf_joints, urdf_text = self.check_urdf(urdf, f"{key}.urdf", MeshResolver(urdf, pkg_dirs))

        names = r.get("joints")
        if not isinstance(names, list) or not names:
            raise self.err(f"{key}.joints", "expected the list of joint names in the order the API reports them")
        for i, j in enumerate(names):
            if j not in urdf_joints:
                known = ", ".join(n for n, t in urdf_joints.items() if t != "fixed")
                raise self.err(f"{key}.joints[{i}]", f"unknown joint {j!r} ({urdf.name} has {known})")
            if urdf_joints[j] not in ("revolute", "continuous", "prismatic"):
                raise self.err(f"{key}.joints[{i}]", f"joint {j!r} is {urdf_joints[j]} in {urdf.name}; "
                               "only revolute, continuous and prismatic joints can be reported")
        if len(set(names)) != len(names):
            raise self.err(f"{key}.joints", "a joint is listed twice")

        try:
            full = pin.buildModelFromUrdf(str(urdf))
            # Every mesh is an absolute path found by our resolver: pinocchio's own package search never runs.
            full_geom = pin.buildGeomFromUrdfString(full, urdf_text, pin.COLLISION)
        except Exception as e:  # pinocchio raises plain RuntimeError/ValueError with multi-line text
            raise self.err(f"{key}.urdf", f"pinocchio cannot load {urdf.name}: {str(e).splitlines()[0]}") from None
        capsules = r.get("capsules", False)
        if not isinstance(capsules, bool):
            raise self.err(f"{key}.capsules", f"expected true or false, got {capsules!r}")
        if capsules:
            full_geom = _cylinders_to_capsules(full_geom)
        lock = [j for j in range(1, full.njoints) if full.names[j] not in names]
        if lock:
            model, geom = pin.buildReducedModel(full, full_geom, lock, pin.neutral(full))
        else:
            model, geom = full, full_geom

        kinds, q_index = [], []
        lower, upper, vel_urdf = [], [], []
        for j in names:
            jid = model.getJointId(j)
            k, nq = model.idx_qs[jid], model.nqs[jid]
            kind = {"revolute": JointKind.REVOLUTE, "prismatic": JointKind.PRISMATIC}.get(urdf_joints[j])
            if kind is None or nq == 2:
                kind = JointKind.CONTINUOUS
            scale = 1000.0 if kind is JointKind.PRISMATIC else 180.0 / np.pi
            kinds.append(kind)
            q_index.append(k)
            if kind is JointKind.CONTINUOUS:
                lower.append(-np.inf)
                upper.append(np.inf)
            else:
                lower.append(model.lowerPositionLimit[k] * scale)
                upper.append(model.upperPositionLimit[k] * scale)
            vel_urdf.append(model.velocityLimit[model.idx_vs[jid]] * scale)
        lo, hi = np.array(lower), np.array(upper)
        revolute = np.array([k is not JointKind.PRISMATIC for k in kinds])
        for j, lim in self.mapping(r.get("limits", {}), f"{key}.limits").items():
            if j not in names:
                raise self.err(f"{key}.limits.{j}", f"unknown joint {j!r} (not in {key}.joints)")
            pair = self.numbers(lim, f"{key}.limits.{j}", 2)
            if revolute[names.index(j)]:
                self.angles(f"{key}.limits.{j}", pair, np.array([True, True]))
            if pair[0] >= pair[1]:
                raise self.err(f"{key}.limits.{j}", f"lower {pair[0]:g} must be below upper {pair[1]:g}")
            lo[names.index(j)], hi[names.index(j)] = pair
        velocity = self.velocity(r.get("velocity"), f"{key}.velocity", names, np.array(vel_urdf))

        base = self.pose(r.get("base", [0, 0, 0, 0, 0, 0]), f"{key}.base")
        self.lengths(f"{key}.base (x, y, z)", base[:3, 3])
        tcp = self.pose(r.get("tcp", [0, 0, 0, 0, 0, 0]), f"{key}.tcp")
        self.lengths(f"{key}.tcp (x, y, z)", tcp[:3, 3])
        flange = r.get("flange")
        if not isinstance(flange, str) or not model.existFrame(flange):
            links = ", ".join(sorted({f.name for f in model.frames if f.type == pin.FrameType.BODY}))
            raise self.err(f"{key}.flange", f"unknown frame {flange!r} ({urdf.name} links: {links})")
        fl = model.frames[model.getFrameId(flange)]
        tcp_frame = pin.Frame("tcp", fl.parentJoint, model.getFrameId(flange),
                              fl.placement * matrix_mm_to_se3(tcp), pin.FrameType.OP_FRAME)
        tcp_id = model.addFrame(tcp_frame)

        targets: dict[str, np.ndarray] = {}
        for t, vals in self.mapping(r.get("targets", {}), f"{key}.targets").items():
            tkey = f"{key}.targets.{t}"
            if not isinstance(vals, list):
                raise self.err(tkey, f"expected a list of {len(names)} joint values, got {vals!r}")
            if len(vals) != len(names):
                raise self.err(tkey, f"{len(vals)} values, robot has {len(names)} joints")
            targets[t] = self.numbers(vals, tkey)
            self.angles(tkey, targets[t], revolute)

        extra = set()
        for i, p in enumerate(r.get("disable_collisions", [])):
            if not (isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p)):
                raise self.err(f"{key}.disable_collisions[{i}]", f"expected [link_a, link_b], got {p!r}")
            extra.add((min(p), max(p)))
        robot = RobotModel(name, urdf, tuple(names), tuple(kinds), tuple(q_index), lo, hi, velocity, targets,
                           base, tcp, model, geom, tcp_id)
        disabled = frozenset(extra | _default_disabled_pairs(robot, all_pairs=not safety.self_collision))
        object.__setattr__(robot, "disabled_pairs", disabled)
        for t, vals in targets.items():
            bad = robot.within_limits(vals)
            if bad:
                raise self.err(f"{key}.targets.{t}", f"outside joint limits at {', '.join(bad)}")
        return robot

    def velocity(self, v: Any, key: str, names: list[str], urdf: np.ndarray) -> np.ndarray | None:
        if v is None:
            return None
        if v == "urdf":
            return urdf
        if isinstance(v, list):
            out = self.numbers(v, key, len(names))
        else:
            out = np.full(len(names), np.nan)
            for j, val in self.mapping(v, key).items():
                if j not in names:
                    raise self.err(f"{key}.{j}", f"unknown joint {j!r} (not in joints)")
                out[names.index(j)] = self.number(val, f"{key}.{j}", positive=True)
            missing = [n for n, x in zip(names, out, strict=True) if np.isnan(x)]
            if missing:
                raise self.err(key, f"missing joints {', '.join(missing)} (or write velocity: urdf)")
        if (out <= 0).any():
            raise self.err(key, "velocity limits must be > 0")
        return out

    def check_urdf(self, urdf: Path, key: str, resolver: MeshResolver) -> tuple[dict[str, str], str]:
        """Joint name -> type, and the URDF text with its collision meshes resolved, after checking the XML
        parses and every collision mesh exists."""
        try:
            root = ET.parse(urdf).getroot()
            text = urdf_with_resolved_meshes(urdf, resolver)
        except ET.ParseError as e:
            raise self.err(key, f"{urdf.name} is not valid XML: {e}") from None
            # every mesh file the model was read from (record --cell stores them in the capture)
            self.files.extend(resolver.resolve(m.get("filename", "")).resolve()
                              for m in root.iterfind("./link/collision/geometry/mesh"))
        except MeshNotFound as e:
            raise self.err(key, f"{urdf.name}: {e}") from None
        return {j.get("name", ""): j.get("type", "") for j in root.iterfind("./joint")}, text


def _cylinders_to_capsules(geom: pin.GeometryModel) -> pin.GeometryModel:
    """URDF has no capsule element. A capsule of the cylinder's radius and length (the cylinder plus two
    hemispherical caps) contains the cylinder, so the swap is conservative, and coal's capsule-capsule test
    is analytic where cylinder pairs need GJK."""
    out = pin.GeometryModel()
    for g in geom.geometryObjects:
        g = pin.GeometryObject(g)
        if isinstance(g.geometry, coal.Cylinder):
            g.geometry = coal.Capsule(g.geometry.radius, 2.0 * g.geometry.halfLength)
        out.addGeometryObject(g)
    return out


def _default_disabled_pairs(robot: RobotModel, all_pairs: bool = False, samples: int = 300) -> set[tuple[str, str]]:
    """The SRDF-like list of link pairs never checked for self collision.

    Disabled: links on the same or adjacent joints (they touch by construction), pairs already in contact at
    the zero configuration (modelling overlap at a joint, as MoveIt's "default" pairs), and pairs in contact
    in every one of ``samples`` random in-limit configurations ("always" pairs). Pairs that merely never
    collided in sampling stay enabled: that is a guess, and this is a safety check.
    """
    model, cm = robot.model, robot.collision_model
    geoms = list(cm.geometryObjects)
    names = [model.frames[g.parentFrame].name for g in geoms]
    candidates: list[tuple[int, int]] = []
    disabled: set[tuple[str, str]] = set()
    for i in range(len(geoms)):
        for j in range(i + 1, len(geoms)):
            a, b = geoms[i].parentJoint, geoms[j].parentJoint
            key = (min(names[i], names[j]), max(names[i], names[j]))
            if names[i] == names[j]:
                continue
            if all_pairs or a == b or model.parents[a] == b or model.parents[b] == a:
                disabled.add(key)
            else:
                candidates.append((i, j))
    if not candidates:
        return disabled
    test = cm.copy()
    test.removeAllCollisionPairs()
    for i, j in candidates:
        test.addCollisionPair(pin.CollisionPair(i, j))
    data, gd = model.createData(), pin.GeometryData(test)
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -180.0)
    hi = np.where(np.isfinite(robot.upper), robot.upper, 180.0)
    configs = np.vstack([np.zeros(robot.n_joints), rng.uniform(lo, hi, (samples, robot.n_joints))])
    always = np.ones(len(candidates), dtype=bool)
    for s, c in enumerate(configs):
        pin.computeCollisions(model, data, test, gd, robot.to_q(c), False)
        hit = np.array([r.isCollision() for r in gd.collisionResults], dtype=bool)
        if s == 0:
            for k in np.flatnonzero(hit):
                i, j = candidates[k]
                disabled.add((min(names[i], names[j]), max(names[i], names[j])))
        else:
            always &= hit
    for k in np.flatnonzero(always):
        i, j = candidates[k]
        disabled.add((min(names[i], names[j]), max(names[i], names[j])))
    return disabled
