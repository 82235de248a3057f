"""The simulated scene: the session's frame tree (frames, boxes, objects) and the project's stateful objects.

Frames, boxes and objects are session settings (gone at LoadProject / UnloadProject); each hangs below a parent
frame, with a pose in mm / deg relative to it. `_frame_world(name)` walks that tree up to the world (robot bases
come from the cell); Reparent refuses a parent that hangs below the child, so the tree keeps no cycle. Object
states are persisted project state.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analyzer.cell.spatial import matrix_to_xyzrpy, xyzrpy_to_matrix
from analyzer.sim.base import DEFAULT_STATEFUL_OBJECTS, Accepted, ControllerBase, Ctx, Refused


class Scene(ControllerBase):
    """The frame tree and the scene handlers."""

    def _frame_world(self, name: str, depth: int = 0) -> np.ndarray:
        """A frame's placement in the world (mm): world, a robot's base, an added frame, box or object."""
        if name == "world":
            return np.eye(4)
        if self.api.project and name in self.project.robots:
            return self.project.robots[name].base
        s = self.session
        entry: tuple[list[float], str] | None = None
        if name in s.frames:
            entry = s.frames[name]
        elif name in s.boxes:
            entry = (s.boxes[name][1], s.boxes[name][2])
        elif name in s.objects:
            entry = (s.objects[name][1], s.objects[name][2])
        if entry is None or depth > 32:
            raise Refused("frame_not_found")
        return self._frame_world(entry[1], depth + 1) @ xyzrpy_to_matrix(entry[0])

    def _known_frame(self, name: str) -> bool:
        try:
            self._frame_world(name)
        except Refused:
            return False
        return True

    # --------------------------------------------------------------------------------------- handlers

    def _h_GetObjectStates(self, x: Ctx) -> Accepted:
        return Accepted({"object_states": dict(self.project.object_states)})

    def _h_GetStatefulObjects(self, x: Ctx) -> Accepted:
        return Accepted({"objects": list(DEFAULT_STATEFUL_OBJECTS)})

    def _set_object_state(self, obj: Any, state: Any) -> None:
        states = DEFAULT_STATEFUL_OBJECTS.get(str(obj))
        if states is None:
            raise Refused("object_not_found")
        if str(state) not in states:
            raise Refused("object_state_not_found")

    def _h_SetObjectState(self, x: Ctx) -> Accepted:
        self._set_object_state(x.args["object_name"], x.args["state_name"])
        self.project.object_states[str(x.args["object_name"])] = str(x.args["state_name"])
        return Accepted()

    def _h_SetWorkcellState(self, x: Ctx) -> Accepted:
        presets = x.args.get("presets") or {}
        states = x.args.get("object_states") or {}
        if not isinstance(presets, dict) or not isinstance(states, dict):
            raise Refused("invalid_argument")
        for r, p in presets.items():  # check everything first: a refused command changes nothing
            self._robot(str(r))
            self._check_preset(str(r), p)
        for o, s in states.items():
            self._set_object_state(o, s)
        for r, p in presets.items():
            self.project.active_preset[str(r)] = str(p)
        for o, s in states.items():
            self.project.object_states[str(o)] = str(s)
        return Accepted()

    def _h_GetFrames(self, x: Ctx) -> Accepted:
        return Accepted({"frames": ["world", *self.project.robots, *self.session.frames]})

    def _name_taken(self, name: str) -> bool:
        s = self.session
        return name == "world" or name in self.project.robots or name in s.frames or name in s.boxes \
            or name in s.objects

    def _pose_arg(self, x: Ctx, key: str = "pose") -> list[float]:
        return x.conn.units.pose_in(x.args.get(key) or [0, 0, 0, 0, 0, 0])

    def _h_AddFrame(self, x: Ctx) -> Accepted:
        name, parent = str(x.args["frame_name"]), str(x.args.get("parent_frame", "world"))
        if self._name_taken(name):
            raise Refused("name_already_exists")
        self._frame_world(parent)
        self.session.frames[name] = (self._pose_arg(x), parent)
        return Accepted()

    def _h_UpdateFrame(self, x: Ctx) -> Accepted:
        name = str(x.args["frame_name"])
        if name not in self.session.frames:
            raise Refused("frame_not_found")
        parent = str(x.args.get("parent_frame") or self.session.frames[name][1])
        self._frame_world(parent)
        pose = self._pose_arg(x) if "pose" in x.args else self.session.frames[name][0]
        self.session.frames[name] = (pose, parent)
        return Accepted()

    def _remove(self, x: Ctx, key: str, table: dict[str, Any], missing: str) -> Accepted:
        """RemoveFrames / RemoveBoxes / RemoveObjects: the ones named (none named: all), or none if one is unknown."""
        names = [str(n) for n in x.args.get(key, list(table))]
        if any(n not in table for n in names):
            raise Refused(missing)
        for n in names:
            del table[n]
        return Accepted()

    def _h_RemoveFrames(self, x: Ctx) -> Accepted:
        return self._remove(x, "frame_names", self.session.frames, "frame_not_found")

    def _h_AddBox(self, x: Ctx) -> Accepted:
        name, parent = str(x.args["box_name"]), str(x.args.get("parent_frame", "world"))
        dims = x.args["size"] if "size" in x.args else x.args["dimensions"]
        if len(dims) != 3 or any(d <= 0 for d in dims):
            raise Refused("invalid_argument")
        if self._name_taken(name):
            raise Refused("name_already_exists")
        self._frame_world(parent)
        lf = x.conn.units.lf
        self.session.boxes[name] = ([d * lf for d in dims], self._pose_arg(x), parent)
        return Accepted()

    def _h_AddObject(self, x: Ctx) -> Accepted:
        name, parent = str(x.args["object_name"]), str(x.args.get("parent_frame", "world"))
        model = str(x.args["object_type"] if "object_type" in x.args else x.args["model_name"])
        if model not in self.project.models:
            raise Refused("model_not_found")
        if self._name_taken(name):
            raise Refused("name_already_exists")
        self._frame_world(parent)
        self.session.objects[name] = (model, self._pose_arg(x), parent)
        return Accepted()

    def _h_RemoveBoxes(self, x: Ctx) -> Accepted:
        return self._remove(x, "box_names", self.session.boxes, "box_not_found")

    def _h_RemoveObjects(self, x: Ctx) -> Accepted:
        return self._remove(x, "object_names", self.session.objects, "object_not_found")

    def _parent_of(self, name: str) -> str | None:
        s = self.session
        for t in (s.frames, s.boxes, s.objects):
            if name in t:
                return str(t[name][-1])
        return None

    def _h_Reparent(self, x: Ctx) -> Accepted:
        a = x.args
        child = str(a["box_name"] if "box_name" in a else a["child_name"])
        parent = str(a["parent_frame"] if "parent_frame" in a else a["parent_name"])
        s = self.session
        table: dict[str, Any] | None = next((t for t in (s.frames, s.boxes, s.objects) if child in t), None)
        if table is None:
            raise Refused("frame_not_found")
        parent_world = self._frame_world(parent)
        # a cycle would make the frame tree unusable: refuse a parent that hangs below the child
        p: str | None = parent
        for _ in range(64):
            if p is None:
                break
            if p == child:
                raise Refused("invalid_argument")
            p = self._parent_of(p)
        entry = table[child]
        pose = entry[0] if table is s.frames else entry[1]
        if x.args.get("keep_world_pose", True):
            pose = matrix_to_xyzrpy(np.linalg.inv(parent_world) @ self._frame_world(child)).tolist()
        if table is s.frames:
            table[child] = (pose, parent)
        else:
            table[child] = (entry[0], pose, parent)
        return Accepted()
