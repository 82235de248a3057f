"""The Foxglove layout shipped with the package (layout.json beside this file), built with the SDK's layout types.

3-D (the cell, robot, targets and contacts), the conversation and the findings (two Log panels), the mode and
robot state (State Transitions), and the mode and joints over time (Plot). `python -m analyzer.foxglove.layout`
rewrites layout.json; a test keeps the shipped file equal to what this builds.
"""

from __future__ import annotations

import importlib.resources
import json
import sys
from pathlib import Path

import foxglove.layouts as fl

from analyzer.foxglove.topics import TOPIC_FINDINGS, TOPIC_LOG, TOPIC_MODE, TOPIC_ROBOTS

ROBOT = "robot1"  # the demo cell's robot; other cells: rename it in the panels' settings (docs/foxglove.md)


def build_layout(robot: str = ROBOT) -> str:
    three_d = fl.ThreeDeePanel(title="Cell", config=fl.ThreeDeeConfig(
        follow_tf="cell", topics={
            "/rapidplan/geometry": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            "/rapidplan/scene": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            "/rapidplan/contacts": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            f"/rapidplan/{robot}/target": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            # the same links as /rapidplan/geometry: off, or each link is drawn twice
            "/robot_description": fl.BaseRendererUrdfTopicSettings(visible=False),
        }))
    lines = fl.LogPanel(title="Conversation", config=fl.LogConfig(topic_to_render=TOPIC_LOG, show_name=True))
    findings = fl.LogPanel(title="Findings", config=fl.LogConfig(topic_to_render=TOPIC_FINDINGS, show_name=True))
    states = fl.StateTransitionsPanel(title="Mode and robot state", config=fl.StateTransitionsConfig(paths=[
        fl.StateTransitionsSeries(value=f"{TOPIC_MODE}.mode", label="mode"),
        fl.StateTransitionsSeries(value=f"{TOPIC_ROBOTS}{robot}.connected", label=f"{robot} connected"),
        fl.StateTransitionsSeries(value=f"{TOPIC_ROBOTS}{robot}.control", label=f"{robot} control"),
        fl.StateTransitionsSeries(value=f"{TOPIC_ROBOTS}{robot}.preset", label=f"{robot} preset"),
    ]))
    plot = fl.PlotPanel(title="Joints (rad) and mode", config=fl.PlotConfig(paths=[
        fl.PlotSeries(value=f"/rapidplan/{robot}/joints.joints[:].position", label="joints"),
        fl.PlotSeries(value=f"{TOPIC_MODE}.value", label="mode", line_interpolation="step"),
    ]))
    right = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=2, content=lines), fl.SplitItem(proportion=1, content=findings)])
    bottom = fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=1, content=states), fl.SplitItem(proportion=1, content=plot)])
    left = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=2, content=three_d), fl.SplitItem(proportion=1, content=bottom)])
    layout = fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=left), fl.SplitItem(proportion=2, content=right)]))
    return json.dumps(json.loads(layout.to_json()), indent=2) + "\n"


def layout_path() -> Path:
    """The shipped layout (a checkout and an installed wheel alike)."""
    return Path(str(importlib.resources.files("analyzer.foxglove") / "layout.json"))


if __name__ == "__main__":
    layout_path().write_text(build_layout())
    sys.exit(0)
