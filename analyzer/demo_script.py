"""The demo's commissioning session: what a PLC programmer sends on the first day with the demo cell.

Each step is one request line and what the client waits for. Four mistakes are deliberate, of the kinds users
make (each is marked MISTAKE and names the rule it should trigger):
- a misspelled optional key (`sped`), silently ignored so the move runs at its default speed (RP115);
- a bad boolean (`complete_move: maybe`), which the controller rejects (RP113, then RP212 for the refusal);
- a direct joint move from home to `fixture_clip` that clips the fixture on the way (RP402, with --cell);
- SetMaxLinearSpeed set before a project reload and not reissued after it, then relied on (RP306).
A second connection switches to CSV and polls, as a cell HMI would.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Step:
    line: str
    wait: str = "response"  # response | delayed | none
    note: str = ""


R = "robot_name: robot1"

PLC_SESSION: tuple[Step, ...] = (
    Step("{topic: GetMode, id: 1}"),
    Step("{topic: LoadProject, id: 2, data: {project_name: demo}}", "delayed"),
    Step("{topic: GetLoadedProject, id: 3}"),
    Step(f"{{topic: SetMaxLinearSpeed, id: 4, data: {{{R}, speed: 250}}}}", note="a TCP speed cap for commissioning"),
    Step(f"{{topic: SetInterruptBehavior, id: 5, data: {{{R}, timeout: 2, complete_move: maybe}}}}",
         note="MISTAKE RP113: 'maybe' is not a boolean"),
    Step("{topic: EnterOperationMode, id: 6}", "delayed"),
    Step(f"{{topic: AcquireControl, id: 7, data: {{{R}}}}}"),
    Step(f"{{topic: Move, id: 8, data: {{{R}, target: home, move_type: roadmap}}}}", "delayed"),
    Step(f"{{topic: GetJointConfiguration, id: 9, data: {{{R}}}}}"),
    Step(f"{{topic: Move, id: 10, data: {{{R}, target: pick_approach, sped: 0.5}}}}", "delayed",
         note="MISTAKE RP115: 'sped' is ignored, the move runs at full speed"),
    Step(f"{{topic: Move, id: 11, data: {{{R}, target: pick, move_type: direct, interp: linear, speed: 0.2}}}}",
         "delayed"),
    Step(f"{{topic: GetTCPPose, id: 12, data: {{{R}}}}}"),
    Step(f"{{topic: CombinedMove, id: 13, data: {{{R}, moves: [{{target: pick_approach}}, "
         "{target: place_approach}, {target: place}]}}", "delayed"),
    Step(f"{{topic: Move, id: 14, data: {{{R}, target: home}}}}", note="queued behind nothing: runs"),
    Step(f"{{topic: Move, id: 15, data: {{{R}, target: place_approach}}}}", note="queued behind id 14"),
    Step(f"{{topic: CancelMove, id: 16, data: {{{R}}}}}", note="cancels the running and the queued move"),
    Step(f"{{topic: GetJointConfiguration, id: 17, data: {{{R}}}}}", note="where did the cancel stop it?"),
    Step(f"{{topic: Move, id: 18, data: {{{R}, target: home, move_type: direct}}}}", "delayed"),
    Step(f"{{topic: Move, id: 19, data: {{{R}, target: fixture_clip, move_type: direct}}}}", "delayed",
         note="MISTAKE RP402: the straight joint path clips the fixture"),
    Step(f"{{topic: GetJointConfiguration, id: 20, data: {{{R}}}}}"),
    Step(f"{{topic: Move, id: 21, data: {{{R}, target: home, move_type: direct}}}}", "delayed"),
    Step("{topic: EnterConfigurationMode, id: 22}"),
    Step("{topic: LoadProject, id: 23, data: {project_name: demo}}", "delayed",
         note="reload: non-persistent settings such as SetMaxLinearSpeed are gone"),
    Step("{topic: EnterOperationMode, id: 24}", "delayed"),
    Step(f"{{topic: Move, id: 25, data: {{{R}, target: pick_approach, move_type: direct, interp: linear}}}}",
         "delayed", note="MISTAKE RP306: relies on the speed cap that the reload dropped"),
    Step(f"{{topic: GetJointConfiguration, id: 26, data: {{{R}}}}}"),
    Step(f"{{topic: Move, id: 27, data: {{{R}, target: home}}}}", "delayed"),
    Step("{topic: EnterConfigurationMode, id: 28}"),
    Step("{topic: GetMode, id: 29}"),
)

HMI_SESSION: tuple[Step, ...] = (
    Step("{topic: SetResponseType, data: {response_type: csv}}"),
    Step("{topic: GetMode}"),
    Step(f"{{topic: GetJointConfiguration, data: {{{R}}}}}"),
    Step(f"{{topic: GetTCPPose, data: {{{R}}}}}"),
    Step("{topic: UserLog, data: {message: hmi_connected}}"),
    Step("{topic: GetMode}"),
)
