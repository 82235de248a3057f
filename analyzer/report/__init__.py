"""The self-contained HTML report: `build_report_data` (capture + findings -> ReportData) and `render_report`."""

from analyzer.report.data import Connection, Lines, ModeInterval, Move, ReportData, build_report_data
from analyzer.report.motion_data import CollisionSnapshot, JointSeries, Kinematics, MoveKinematics
from analyzer.report.render import render_report, script_json

__all__ = [
    "CollisionSnapshot",
    "Connection",
    "JointSeries",
    "Kinematics",
    "Lines",
    "ModeInterval",
    "Move",
    "MoveKinematics",
    "ReportData",
    "build_report_data",
    "render_report",
    "script_json",
]
