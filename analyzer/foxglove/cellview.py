"""The cell's channels, shared by the export and the live server: what a cell model shows in Foxglove's 3-D panel.

- `/robot_description` (`/robot_description/<robot>` with several robots): the URDF text, for the URDF layer;
- `/rapidplan/geometry`: each robot's links as entities locked to their link frames;
- `/rapidplan/scene`: the cell's obstacles, and its boxes as the session changes them (AddBox/RemoveBoxes);
- `/rapidplan/<robot>/tf` and `/rapidplan/<robot>/joints`: the robot's frames (cell -> base -> each URDF link)
  and joint states at each known configuration;
- `/rapidplan/<robot>/target`: the planned target of a move as a translucent robot (the export).

A robot's frames are written only forward in time on its channel. Until the first configuration is known only
its base frame exists; the first configuration is then also written at `first_ns`, so the robot stands there
from the start instead of being absent.
"""

from __future__ import annotations

from typing import Any

import foxglove
import numpy as np
from foxglove.channels import FrameTransformsChannel, JointStatesChannel, SceneUpdateChannel
from foxglove.messages import SceneEntityDeletion, SceneEntityDeletionType, SceneUpdate
from orjson import dumps

from analyzer.cell import Cell, Shape
from analyzer.foxglove import scene as sc
from analyzer.foxglove.topics import timestamp

TOPIC_DESCRIPTION = "/robot_description"
TOPIC_GEOMETRY = "/rapidplan/geometry"
TOPIC_SCENE = "/rapidplan/scene"
DESCRIPTION_SCHEMA: dict[str, Any] = {
    "title": "std_msgs/String",
    "description": "The robot's URDF text (as ROS publishes robot_description), for the 3-D panel's URDF layer.",
    "type": "object",
    "properties": {"data": {"type": "string"}},
    "required": ["data"],
}
Boxes = dict[str, tuple[np.ndarray, np.ndarray]]  # name -> (size mm, pose 4x4 in the cell frame, mm)


class RobotChannels:
    """The channels of one robot and the last time written on them."""

    def __init__(self, name: str, scene: sc.RobotScene, ctx: foxglove.Context) -> None:
        self.name = name
        self.scene = scene
        self.tf = FrameTransformsChannel(f"/rapidplan/{name}/tf", context=ctx)
        self.joints = JointStatesChannel(f"/rapidplan/{name}/joints", context=ctx)
        self.target = SceneUpdateChannel(f"/rapidplan/{name}/target", context=ctx)
        self.last_tf = 0
        self.last_target = 0
        self.shown = False  # a configuration of it has been written


class CellView:
    """Writes a cell's robots, geometry and boxes on `ctx`; counts the messages (`messages`)."""

    def __init__(self, cell: Cell, ctx: foxglove.Context) -> None:
        self.cell = cell
        self.messages = 0
        self.samples = 0
        self.first_ns = 0
        names = sc.frame_names(cell)
        self.robots = {name: RobotChannels(name, sc.RobotScene(name, robot, names[name]), ctx)
                       for name, robot in cell.robots.items()}
        self.geometry = SceneUpdateChannel(TOPIC_GEOMETRY, context=ctx)
        self.scene = SceneUpdateChannel(TOPIC_SCENE, context=ctx)
        self.descriptions = {
            name: foxglove.Channel(TOPIC_DESCRIPTION if len(cell.robots) == 1 else f"{TOPIC_DESCRIPTION}/{name}",
                                   schema=DESCRIPTION_SCHEMA, message_encoding="json", context=ctx)
            for name in cell.robots}
        self.boxes: Boxes = {}
        self._cell_boxes = {o.name: o for o in cell.obstacles if o.shape is Shape.BOX}

    def start(self, t: int) -> None:
        """What the cell gives before anything happens: URDF, link geometry, obstacles, robot bases."""
        self.first_ns = t
        self.statics(t)
        for rb in self.robots.values():
            rb.tf.log(rb.scene.transforms(None, t), log_time=t)
            rb.last_tf = t
            self.messages += 1

    def statics(self, t: int) -> None:
        """The URDF text, the links' geometry and the cell's fixed obstacles (again for a viewer that subscribed
        late: the live server calls this on each subscription)."""
        for name, rb in self.robots.items():
            self.descriptions[name].log(dumps({"data": rb.scene.urdf_text}), log_time=t)
        self.geometry.log(SceneUpdate(entities=[e for rb in self.robots.values() for e in rb.scene.link_entities(t)]),
                          log_time=t)
        static = [sc.obstacle_prims(o).entity(sc.CELL_FRAME, f"obstacle/{o.name}", t)
                  for o in self.cell.obstacles if o.shape is not Shape.BOX]
        self.scene.log(SceneUpdate(entities=static), log_time=t)
        self.messages += 2 + len(self.robots)

    def sample(self, robot: str, t: int, q: np.ndarray) -> bool:
        """The robot at configuration `q` (mm/deg, API order) at `t`; False when it is not the cell's or `t` is
        before what its channel already has."""
        rb = self.robots.get(robot)
        if rb is None or t < rb.last_tf:
            return False
        if not rb.shown:
            rb.shown = True
            if t > self.first_ns:
                rb.tf.log(rb.scene.transforms(q, self.first_ns), log_time=self.first_ns)
                self.messages += 1
        rb.last_tf = t
        rb.tf.log(rb.scene.transforms(q, t), log_time=t)
        rb.joints.log(rb.scene.joint_states(q, t), log_time=t)
        self.samples += 1
        self.messages += 2
        return True

    def update_boxes(self, boxes: Boxes, t: int, again: bool = False) -> None:
        """The boxes as known now: deletions for the removed, entities for the new or changed (all: `again`)."""
        old = {} if again else self.boxes
        deletions = [SceneEntityDeletion(timestamp=timestamp(t), type=SceneEntityDeletionType.MatchingId,
                                         id=f"box/{n}") for n in old if n not in boxes]
        entities = [sc.box_entity(n, size, pose, t, session=self._is_session_box(n, size, pose))
                    for n, (size, pose) in boxes.items()
                    if n not in old or not (_same(old[n][0], size) and _same(old[n][1], pose))]
        self.boxes = boxes
        if deletions or entities:
            self.scene.log(SceneUpdate(deletions=deletions, entities=entities), log_time=t)
            self.messages += 1

    def _is_session_box(self, name: str, size: np.ndarray, pose: np.ndarray) -> bool:
        """Added by the session (AddBox), or a cell box the session replaced."""
        o = self._cell_boxes.get(name)
        return o is None or not (np.allclose(o.size_mm, size) and np.allclose(o.pose, pose))


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a is b or bool(np.array_equal(a, b))
