# Rule catalog: the fixed contract of shared/design/rule-catalog.md (codes, symbols, severities) with rationale,
# spec section, liveness and bad/good examples. Examples use the data of rules/rapidplan-2.4.yaml.
#
# Examples. Every rule has an executable `bad` and `good` example; tests/test_checks.py runs each one through
# the real Checker after writing it to a real MCAP file with the project's writer and reading it back: the bad
# one must raise the rule's code, the good one neither that code nor any warning or error. There are no prose
# examples (a string where steps are expected fails the test).
# - RP1xx may give one request line as a string: the client sends it (CRLF implied; RP101's bad line spells
#   out its bare LF) and the capture ends there, so only the line itself is judged.
# - Otherwise an example is a conversation: a list of steps, played in order by Script.play
#   (analyzer/checks/script.py). Each step is 1 ms after the previous one unless it says `after: SECONDS`.
#     {dir: client|controller, line: '...'}         a line on connection 1 (CRLF added); `conn: N` for another
#                                                   connection, which opens at its first line
#     {event: open, conn: N, client: 'IP:PORT'}     a connection opens (to give it a client address)
#     {event: close, conn: N, by: client|controller, reason: eof}   an orderly close (or another reason)
#     {event: reset, conn: N, by: controller}       the connection fails (TCP reset) and closes
#     {event: gap, conn: N, dir: controller, lines: 120}   the recorder lost lines (its queue was full)
#     {event: recorder-killed}                      the recorder dies here: the file keeps what came before,
#                                                   without its summary and footer; later steps are lost
#   After the last step the example waits 10 s (past every reply timeout), then the client closes every
#   connection still open. Replies are YAML unless the conversation switches to CSV.
# - `cell: demo` on a rule runs its examples with the shipped demo cell (analyzer/data/cells/demo/cell.yaml:
#   robot1, a six-axis arm, its targets home, pick_approach, pick, ..., fixture_clip, and a table, a fixture and
#   a wall), which turns on the RP4xx kinematic replay; the examples' GetJointConfiguration and GetTCPPose
#   replies are configurations and poses of that cell.
# Conversations that need OPERATION mode start with the same setup: GetMode -> CONFIG, LoadProject (seq 1, its
# DelayedResponse), EnterOperationMode (a plain code-0 Response: connects the robots; RTR holds control).

# Who must act on a finding: each rule family has a responsibility, a rule may name its own (`responsibility:`).
# The report's "who must fix what" summary, each finding and the JSON findings (`responsibility`) read it here.
responsibilities:
  client: {label: the PLC / robot program, text: "the client sent something the API does not accept, or in the wrong order"}
  controller: {label: the controller, text: "the controller (its firmware or configuration) answered against the API"}
  cell-model: {label: the cell model, text: "the cell model (cell.yaml, URDF, targets) does not match the real cell"}
  capture: {label: the capture, text: "the recording is damaged, incomplete or does not show enough (no joint samples during a move): record again, with --observe-joints where paths matter"}
  spec-drift: {label: the API spec (spec drift), text: "the controller behaves differently from rules/; check the firmware version or run spec-diff"}
families:
  RP1: client
  RP2: controller
  RP3: client
  RP4: client
  RP5: capture

rules:
  # ------------------------------------------------------------ RP1xx request formation
  - code: RP101
    symbol: missing-crlf
    severity: warning
    rationale: "Requests are terminated by CR LF; a bare LF, bare CR or no terminator before close may not be framed by the controller (section 3.1)."
    section: '3.1'
    live: true
    bad: "{topic: GetMode}\n"
    good: '{topic: GetMode}'
  - code: RP102
    symbol: request-too-long
    severity: error
    rationale: "A request of 2 KB or more is discarded by the networking layer and the connection is closed (section 3.1)."
    section: '3.1'
    live: true
    bad: '{topic: UserLog, data: {message: xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx}}'
    good: '{topic: UserLog, data: {message: short_note}}'
  - code: RP103
    symbol: not-inline-yaml
    severity: error
    rationale: "Every request is one inline (flow) YAML mapping (section 3.1)."
    section: '3.1'
    live: true
    bad: '{topic: GetMode'
    good: '{topic: GetMode}'
  - code: RP104
    symbol: missing-topic
    severity: error
    rationale: "The topic key selects the function; without it nothing can be executed (section 3.2)."
    section: '3.2'
    live: true
    bad: '{type: Command, id: 1}'
    good: '{topic: GetMode, type: Command, id: 1}'
  - code: RP105
    symbol: unknown-topic
    severity: error
    rationale: "A topic not in the 2.4 API (compared case-insensitively) is rejected (section 3.2.1)."
    section: '3.2.1'
    live: true
    bad: '{topic: GetModes}'
    good: '{topic: getmode}'
  - code: RP107
    symbol: invalid-request-type
    severity: error
    rationale: "The only request type is Command (section 3.2)."
    section: '3.2'
    live: true
    bad: '{topic: GetMode, type: Query}'
    good: '{topic: GetMode, type: Command}'
  - code: RP108
    symbol: invalid-id
    severity: error
    rationale: "An id must be a string or an int so replies can echo it (section 3.2)."
    section: '3.2'
    live: true
    bad: '{topic: GetMode, id: [1, 2]}'
    good: '{topic: GetMode, id: cycle-7}'
  - code: RP109
    symbol: missing-required-argument
    severity: error
    rationale: "A required key must be present and spelled exactly, otherwise the request is rejected (section 3.2.1)."
    section: '3.2.1'
    live: true
    bad: '{topic: LoadProject, data: {project: cell_a}}'
    good: '{topic: LoadProject, data: {project_name: cell_a}}'
  - code: RP110
    symbol: invalid-argument-value
    severity: error
    rationale: "A provided key must hold a value of the right type and allowed set, otherwise the request is rejected (section 3.2.1)."
    section: '3.2.1'
    live: true
    bad: '{topic: Move, data: {robot_name: robot1, target: pick_1, move_type: teleport}}'
    good: '{topic: Move, data: {robot_name: robot1, target: pick_1, move_type: direct}}'
  - code: RP111
    symbol: argument-out-of-range
    severity: error
    rationale: "A valid value outside the specified range is rejected (section 3.2.1), e.g. Move speed 0.01-1.0."
    section: '3.2.1'
    live: true
    bad: '{topic: Move, data: {robot_name: robot1, target: pick_1, speed: 1.5}}'
    good: '{topic: Move, data: {robot_name: robot1, target: pick_1, speed: 0.5}}'
  - code: RP112
    symbol: invalid-string-characters
    severity: error
    rationale: "Strings may contain only letters, digits, hyphens and underscores (section 3.2.1)."
    section: '3.2.1'
    live: true
    bad: '{topic: LoadProject, data: {project_name: cell.a}}'
    good: '{topic: LoadProject, data: {project_name: cell-a}}'
  - code: RP113
    symbol: invalid-boolean
    severity: error
    rationale: "A boolean argument not in the accepted spellings is rejected (section 3.2.2)."
    section: '3.2.2'
    live: true
    bad: '{topic: ClearFaults, data: {reset_connection: maybe}}'
    good: '{topic: ClearFaults, data: {reset_connection: no}}'
  - code: RP114
    symbol: null-like-string
    severity: warning
    rationale: "null, ~, '', Null, NULL are ordinary strings: looked up literally and rejected with a *_NOT_FOUND error (section 3.3)."
    section: '3.3'
    live: true
    bad: '{topic: LoadProject, data: {project_name: NULL}}'
    good: '{topic: LoadProject, data: {project_name: cell_a}}'
  - code: RP115
    symbol: unknown-argument
    severity: warning
    rationale: "Keys the topic does not define are silently ignored, so a misspelled optional key falls back to its default (section 3.2.1)."
    section: '3.2.1'
    live: true
    bad: '{topic: Move, data: {robot_name: robot1, target: pick_1, sped: 0.2}}'
    good: '{topic: Move, data: {robot_name: robot1, target: pick_1, speed: 0.2}}'
  - code: RP116
    symbol: deprecated-topic
    severity: warning
    rationale: "GetJointAngles is deprecated since 2.2 and replaced by GetJointConfiguration (revision 2022/12/05)."
    section: '7.24'
    live: true
    bad: '{topic: GetJointAngles, data: {robot_name: robot1}}'
    good: '{topic: GetJointConfiguration, data: {robot_name: robot1}}'
  - code: RP117
    symbol: non-ascii
    severity: error
    rationale: "The API is an ASCII protocol; bytes outside printable ASCII are not valid in a request (sections 3.1, 3.2.1)."
    section: '3.1'
    live: true
    bad: '{topic: UserLog, data: {message: "Zelle 3 gestört"}}'
    good: '{topic: UserLog, data: {message: "Zelle 3 gestoert"}}'
  - code: RP118
    symbol: unsupported-move-combination
    severity: error
    rationale: "Section 5 matrix: config goals do not support planning moves, and external_axes is only valid with pose goals."
    section: '5'
    live: true
    bad: '{topic: Move, data: {robot_name: robot1, config: [0, -30, 60, 0, 45, 0], move_type: planning}}'
    good: '{topic: Move, data: {robot_name: robot1, config: [0, -30, 60, 0, 45, 0], move_type: direct}}'

  # ------------------------------------------------------------ RP2xx replies and pairing
  - code: RP201
    symbol: missing-response
    severity: error
    rationale: "A Response is always returned for every request (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
  - code: RP202
    symbol: unsolicited-response
    severity: error
    rationale: "Each Response answers one request; a Response with none outstanding means lost pairing (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: controller, line: '{topic: GetMode, type: Response, data: {mode: CONFIG}}'}
    good:
      - {dir: client, line: '{topic: GetMode}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, data: {mode: CONFIG}}'}
  - code: RP203
    symbol: response-topic-mismatch
    severity: error
    rationale: "A Response carries the topic of the request it answers (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 2}'}
      - {dir: controller, line: '{topic: GetUnits, type: Response, id: 2, data: {length: mm, angle: deg}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 2}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 2, data: {mode: CONFIG}}'}
  - code: RP204
    symbol: response-id-mismatch
    severity: error
    rationale: "Any id provided in the request is returned in the matching YAML responses (section 3.2)."
    section: '3.2'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 5}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 6, data: {mode: CONFIG}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 5}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 5, data: {mode: CONFIG}}'}
  - code: RP205
    symbol: missing-delayed-response
    severity: error
    rationale: "A Response with a seq announces a DelayedResponse with the same seq (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
  - code: RP206
    symbol: orphan-delayed-response
    severity: error
    rationale: "Feedback and DelayedResponse match an earlier Response by its seq (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 9}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 9}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 9}}'}
  - code: RP207
    symbol: duplicate-seq
    severity: error
    rationale: "Sequence numbers are globally unique (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: LoadProject, id: 3, data: {project_name: cell_b}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 3, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 3, data: {seq: 1}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: LoadProject, id: 3, data: {project_name: cell_b}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 3, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 3, data: {seq: 2}}'}
  - code: RP208
    symbol: feedback-after-delayed
    severity: error
    rationale: "Feedback reports intermediate events before completion; nothing follows the DelayedResponse of a seq (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: CombinedMove, id: 3, data: {robot_name: robot1, moves: [{target: pick_1}, {target: place_1}]}}'}
      - {dir: controller, line: '{topic: CombinedMove, type: Response, id: 3, data: {seq: 3}}'}
      - {dir: controller, line: '{topic: CombinedMove, type: Feedback, id: 3, data: {seq: 3, segment: 0}}'}
      - {dir: controller, line: '{topic: CombinedMove, type: DelayedResponse, id: 3, data: {seq: 3}}'}
      - {dir: controller, line: '{topic: CombinedMove, type: Feedback, id: 3, data: {seq: 3, segment: 1}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: CombinedMove, id: 3, data: {robot_name: robot1, moves: [{target: pick_1}, {target: place_1}]}}'}
      - {dir: controller, line: '{topic: CombinedMove, type: Response, id: 3, data: {seq: 3}}'}
      - {dir: controller, line: '{topic: CombinedMove, type: Feedback, id: 3, data: {seq: 3, segment: 0}}'}
      - {dir: controller, line: '{topic: CombinedMove, type: Feedback, id: 3, data: {seq: 3, segment: 1}}'}
      - {dir: controller, line: '{topic: CombinedMove, type: DelayedResponse, id: 3, data: {seq: 3}}'}
  - code: RP209
    symbol: wrong-response-format
    severity: error
    rationale: "After SetResponseType the controller answers that connection (or new ones from the IP with set_ip_default) in the selected format (sections 3.3, 6.1)."
    section: '6.1'
    live: true
    bad:
      - {dir: client, line: '{topic: SetResponseType, data: {response_type: csv}}'}
      - {dir: controller, line: 'SetResponseType,0'}
      - {dir: client, line: '{topic: GetMode}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, data: {mode: CONFIG}}'}
    good:
      - {dir: client, line: '{topic: SetResponseType, data: {response_type: csv}}'}
      - {dir: controller, line: 'SetResponseType,0'}
      - {dir: client, line: '{topic: GetMode}'}
      - {dir: controller, line: 'GetMode,0,CONFIG'}
  - code: RP210
    symbol: malformed-response
    severity: error
    rationale: "Replies are either an inline-YAML reply mapping or a CSV line 'Topic,code,...' (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
  - code: RP211
    symbol: accepted-invalid-request
    severity: warning
    responsibility: spec-drift
    rationale: "A documented formation rule says the request must be rejected; a code 0 reply means a controller bug or spec drift (section 3.2.1). Against a fact we only inferred or assumed the controller is the better witness: the formation finding becomes one warning instead, and spec-diff lists it."
    section: '3.2.1'
    live: true
    bad:
      - {dir: client, line: '{topic: ClearFaults, id: 1, data: {reset_connection: maybe}}'}
      - {dir: controller, line: '{topic: ClearFaults, type: Response, id: 1}'}
    good:
      - {dir: client, line: '{topic: ClearFaults, id: 1, data: {reset_connection: no}}'}
      - {dir: controller, line: '{topic: ClearFaults, type: Response, id: 1}'}
  - code: RP212
    symbol: request-failed
    severity: info
    responsibility: client
    rationale: "A Response or DelayedResponse with a non-zero code reports a failed request; the code's name is shown (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_x}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, error: {code: 3002, msg: PROJECT_NOT_FOUND}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
  - code: RP213
    symbol: oversize-not-closed
    severity: warning
    responsibility: spec-drift
    rationale: "The controller must close the connection after a 2 KB+ request (section 3.1); keeping it open means the limit differs."
    section: '3.1'
    live: true
    bad:
      - {dir: client, line: '{topic: UserLog, data: {message: xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx}}'}
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
  - code: RP214
    symbol: slow-response
    severity: warning
    rationale: "The immediate Response should follow quickly; long work is reported by a DelayedResponse (section 3.3). The threshold is configurable."
    section: transport
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}', after: 3.0}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}', after: 0.004}
  - code: RP215
    symbol: csv-field-count
    severity: warning
    responsibility: spec-drift
    rationale: "CSV replies have a fixed field order with no optional fields; a count that differs from the spec breaks positional parsers (section 3.3)."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: SetResponseType, data: {response_type: csv}}'}
      - {dir: controller, line: 'SetResponseType,0'}
      - {dir: client, line: '{topic: GetMode}'}
      - {dir: controller, line: 'GetMode,0'}
    good:
      - {dir: client, line: '{topic: SetResponseType, data: {response_type: csv}}'}
      - {dir: controller, line: 'SetResponseType,0'}
      - {dir: client, line: '{topic: GetMode}'}
      - {dir: controller, line: 'GetMode,0,CONFIG'}
  - code: RP216
    symbol: data-on-error-reply
    severity: warning
    rationale: "If an error occurs, data will not be returned, and the error key is a mapping of code and msg (section 3.3); a client that reads data on failure, or a msg-less error, goes wrong. The seq of a long command's reply is its pairing key, not data."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, error: {code: 1001, msg: RTR_SERVER_ERROR}, data: {mode: CONFIG}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, error: {code: 1001, msg: RTR_SERVER_ERROR}}'}
  - code: RP217
    symbol: delayed-without-seq
    severity: error
    rationale: "Both the immediate and the delayed responses carry the globally unique seq so that the DelayedResponse can be matched to its command (section 3.3); one without it cannot be matched safely."
    section: '3.3'
    live: true
    bad:
      - {dir: client, line: '{topic: LoadProject, id: 1, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 1, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 1}'}
    good:
      - {dir: client, line: '{topic: LoadProject, id: 1, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 1, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 1, data: {seq: 1}}'}
  - code: RP218
    symbol: ip-default-through-proxy
    severity: warning
    responsibility: client
    rationale: "set_ip_default makes a setting the default for new sockets from the same client IP (section 6.1, SetResponseType/SetUnits). Through `record` every client reaches the controller from the proxy's one address, so the default reaches clients from other addresses too. Confidence documented: the per-IP rule is documented, and the capture's metadata (client_source) and connection events say the controller saw one address for several clients."
    section: '6.1'
    live: true
    bad:
      - {dir: client, line: '{topic: SetUnits, id: 1, data: {length: m, angle: rad, set_ip_default: true}}'}
      - {dir: controller, line: '{topic: SetUnits, type: Response, id: 1}'}
      - {event: open, conn: 2, client: '10.0.0.7:40001'}
      - {conn: 2, dir: client, line: '{topic: GetUnits, id: 2}'}
      - {conn: 2, dir: controller, line: '{topic: GetUnits, type: Response, id: 2, data: {length: m, angle: rad}}'}
    good:
      - {dir: client, line: '{topic: SetUnits, id: 1, data: {length: m, angle: rad}}'}
      - {dir: controller, line: '{topic: SetUnits, type: Response, id: 1}'}
      - {event: open, conn: 2, client: '10.0.0.7:40001'}
      - {conn: 2, dir: client, line: '{topic: GetUnits, id: 2}'}
      - {conn: 2, dir: controller, line: '{topic: GetUnits, type: Response, id: 2, data: {length: mm, angle: deg}}'}

  # ------------------------------------------------------------ RP3xx modes and state
  - code: RP301
    symbol: command-not-allowed-in-mode
    severity: warning
    rationale: "Each command is accepted only in some modes (e.g. CancelMove only in OPERATION, revision 2022/05/12); elsewhere it is refused."
    section: '6.4'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: CancelMove, id: 2, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: CancelMove, type: Response, id: 2, error: {code: 2001, msg: SERVER_NOT_IN_OPERATION_MODE}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: CancelMove, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: CancelMove, type: Response, id: 3}'}
  - code: RP302
    symbol: accepted-in-wrong-mode
    severity: error
    responsibility: controller
    rationale: "The controller answered code 0 to a command its current mode must refuse (mode table of rapidplan-2.4.yaml)."
    section: '6.4'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: CancelMove, id: 2, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: CancelMove, type: Response, id: 2}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: CancelMove, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: CancelMove, type: Response, id: 3}'}
  - code: RP303
    symbol: mode-mismatch
    severity: warning
    responsibility: controller
    rationale: "GetMode should report the mode the session's successful mode changes imply (sections 6.4, 6.10, 6.11)."
    section: '6.4'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: GetMode, id: 3}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 3, data: {mode: CONFIG}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: GetMode, id: 3}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 3, data: {mode: OPERATION}}'}
  - code: RP304
    symbol: move-without-control
    severity: warning
    rationale: "A move needs the robot connected and under RTR control; after ReleaseControl the robot program owns it (sections 7.3-7.6)."
    section: '7.5'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: ReleaseControl, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: ReleaseControl, type: Response, id: 3}'}
      - {dir: client, line: '{topic: Move, id: 4, data: {robot_name: robot1, target: pick_1}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 4, error: {code: 2103, msg: ROBOT_NOT_IN_CONTROL}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: Move, id: 4, data: {robot_name: robot1, target: pick_1}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 4, data: {seq: 3}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 4, data: {seq: 3}}'}
  - code: RP305
    symbol: preset-axes-change-without-release
    severity: warning
    rationale: "ReleaseControl must be called before SetRobotPreset when the new preset changes the robot's number of axes (revision 2022/05/12)."
    section: '7.11'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: SetRobotPreset, id: 3, data: {robot_name: robot1, preset_name: no_rail}}'}
      - {dir: controller, line: '{topic: SetRobotPreset, type: Response, id: 3}'}
      - {dir: client, line: '{topic: GetJointConfiguration, id: 4, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 4, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: ReleaseControl, id: 5, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: ReleaseControl, type: Response, id: 5}'}
      - {dir: client, line: '{topic: SetRobotPreset, id: 6, data: {robot_name: robot1, preset_name: on_rail}}'}
      - {dir: controller, line: '{topic: SetRobotPreset, type: Response, id: 6}'}
      - {dir: client, line: '{topic: AcquireControl, id: 7, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: AcquireControl, type: Response, id: 7}'}
      - {dir: client, line: '{topic: GetJointConfiguration, id: 8, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 8, data: {joints: [0, -20, 0, 0, 110, 0, 500]}}'}
      - {dir: client, line: '{topic: SetRobotPreset, id: 9, data: {robot_name: robot1, preset_name: no_rail}}'}
      - {dir: controller, line: '{topic: SetRobotPreset, type: Response, id: 9}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: SetRobotPreset, id: 3, data: {robot_name: robot1, preset_name: no_rail}}'}
      - {dir: controller, line: '{topic: SetRobotPreset, type: Response, id: 3}'}
      - {dir: client, line: '{topic: GetJointConfiguration, id: 4, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 4, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: ReleaseControl, id: 5, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: ReleaseControl, type: Response, id: 5}'}
      - {dir: client, line: '{topic: SetRobotPreset, id: 6, data: {robot_name: robot1, preset_name: on_rail}}'}
      - {dir: controller, line: '{topic: SetRobotPreset, type: Response, id: 6}'}
      - {dir: client, line: '{topic: AcquireControl, id: 7, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: AcquireControl, type: Response, id: 7}'}
      - {dir: client, line: '{topic: GetJointConfiguration, id: 8, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 8, data: {joints: [0, -20, 0, 0, 110, 0, 500]}}'}
      - {dir: client, line: '{topic: ReleaseControl, id: 9, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: ReleaseControl, type: Response, id: 9}'}
      - {dir: client, line: '{topic: SetRobotPreset, id: 10, data: {robot_name: robot1, preset_name: no_rail}}'}
      - {dir: controller, line: '{topic: SetRobotPreset, type: Response, id: 10}'}
      - {dir: client, line: '{topic: AcquireControl, id: 11, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: AcquireControl, type: Response, id: 11}'}
  - code: RP306
    symbol: setting-lost-after-reload
    severity: warning
    rationale: "SetMaxLinearSpeed, SetMaxLinearAcceleration, SetAlternateLocation, SetInterruptBehavior, SetResponseType, SetUnits and scene modeling are not persistent; they must be reissued after a reload or reconnect (section 3.5)."
    section: '3.5'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: SetMaxLinearSpeed, id: 3, data: {robot_name: robot1, speed: 250}}'}
      - {dir: controller, line: '{topic: SetMaxLinearSpeed, type: Response, id: 3}'}
      - {dir: client, line: '{topic: EnterConfigurationMode, id: 4}'}
      - {dir: controller, line: '{topic: EnterConfigurationMode, type: Response, id: 4}'}
      - {dir: client, line: '{topic: UnloadProject, id: 5}'}
      - {dir: controller, line: '{topic: UnloadProject, type: Response, id: 5}'}
      - {dir: client, line: '{topic: LoadProject, id: 6, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 6, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 6, data: {seq: 2}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 7}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 7}'}
      - {dir: client, line: '{topic: Move, id: 8, data: {robot_name: robot1, pose: [500, 0, 400, 0, 180, 0], interp: linear}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 8, data: {seq: 3}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 8, data: {seq: 3}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {dir: client, line: '{topic: SetMaxLinearSpeed, id: 3, data: {robot_name: robot1, speed: 250}}'}
      - {dir: controller, line: '{topic: SetMaxLinearSpeed, type: Response, id: 3}'}
      - {dir: client, line: '{topic: EnterConfigurationMode, id: 4}'}
      - {dir: controller, line: '{topic: EnterConfigurationMode, type: Response, id: 4}'}
      - {dir: client, line: '{topic: UnloadProject, id: 5}'}
      - {dir: controller, line: '{topic: UnloadProject, type: Response, id: 5}'}
      - {dir: client, line: '{topic: LoadProject, id: 6, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 6, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 6, data: {seq: 2}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 7}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 7}'}
      - {dir: client, line: '{topic: SetMaxLinearSpeed, id: 8, data: {robot_name: robot1, speed: 250}}'}
      - {dir: controller, line: '{topic: SetMaxLinearSpeed, type: Response, id: 8}'}
      - {dir: client, line: '{topic: Move, id: 9, data: {robot_name: robot1, pose: [500, 0, 400, 0, 180, 0], interp: linear}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 9, data: {seq: 3}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 9, data: {seq: 3}}'}
  - code: RP307
    symbol: unsynchronized-multi-source
    severity: warning
    rationale: "Commands from several sources are not ordered between each other; per-robot order is deterministic only when each response is awaited (section 3.6)."
    section: '3.6'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {event: open, conn: 2, client: '10.0.0.2:50002'}
      - {dir: client, line: '{topic: Move, id: 3, data: {robot_name: robot1, target: pick_1}}'}
      - {dir: client, conn: 2, line: '{topic: SetRobotPreset, id: 1, data: {robot_name: robot1, preset_name: gripper_open}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 3, data: {seq: 2}}'}
      - {dir: controller, conn: 2, line: '{topic: SetRobotPreset, type: Response, id: 1}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 3, data: {seq: 2}}', after: 2.0}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}
      - {event: open, conn: 2, client: '10.0.0.2:50002'}
      - {dir: client, line: '{topic: Move, id: 3, data: {robot_name: robot1, target: pick_1}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 3, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 3, data: {seq: 2}}', after: 2.0}
      - {dir: client, conn: 2, line: '{topic: SetRobotPreset, id: 1, data: {robot_name: robot1, preset_name: gripper_open}}'}
      - {dir: controller, conn: 2, line: '{topic: SetRobotPreset, type: Response, id: 1}'}
  - code: RP308
    symbol: command-during-fault
    severity: warning
    rationale: "In FAULT mode only ClearFaults, GetMode and read-only queries make sense; other commands are refused until faults are cleared (section 6.5)."
    section: '6.5'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: FAULT}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, error: {code: 2104, msg: SERVER_IN_FAULT_MODE}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: FAULT}}'}
      - {dir: client, line: '{topic: ClearFaults, id: 2}'}
      - {dir: controller, line: '{topic: ClearFaults, type: Response, id: 2}'}
      - {dir: client, line: '{topic: GetMode, id: 3}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 3, data: {mode: CONFIG}}'}
  - code: RP309
    symbol: no-project-loaded
    severity: warning
    rationale: "EnterOperationMode and moves need a loaded project (sections 6.6, 6.10)."
    section: '6.6'
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 2}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 2, error: {code: 2101, msg: NO_PROJECT_LOADED}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20}'}

  # ------------------------------------------------------------ RP4xx kinematic replay (cell model)
  - code: RP401
    symbol: joint-limit-violation
    severity: error
    rationale: "A goal, reported or interpolated configuration outside the robot's joint limits cannot be executed (section 7.14)."
    section: '7.14'
    live: false
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, config: [0, -20, 0, 0, 110, 380], move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, config: [-24.23, 30.57, -40.72, 0, 100.15, -24.23], move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
  - code: RP402
    symbol: collision
    severity: error
    rationale: "The reconstructed motion must be free of self and environment collision (cell obstacles plus boxes/objects added in the session, section 8)."
    section: '7.14'
    live: false
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, target: fixture_clip, move_type: direct, interp: joint}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: RemoveBoxes, id: 2, data: {box_names: [fixture]}}'}
      - {dir: controller, line: '{topic: RemoveBoxes, type: Response, id: 2}'}
      - {dir: client, line: '{topic: Move, id: 3, data: {robot_name: robot1, target: fixture_clip, move_type: direct, interp: joint}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 3, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 3, data: {seq: 1}}', after: 2.0}
  - code: RP403
    symbol: clearance-below-margin
    severity: warning
    rationale: "Minimum distance to obstacles along the motion is below the configured safety margin."
    section: '7.14'
    live: false
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [-24.23, 30.57, -40.72, 0, 100.15, -24.23]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, config: [-24.23, 44.07, -40.72, 0, 100.15, -24.23], move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [-24.23, 30.57, -40.72, 0, 100.15, -24.23]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, target: pick, move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
  - code: RP404
    symbol: tcp-pose-mismatch
    severity: error
    responsibility: cell-model
    rationale: "GetTCPPose must agree with forward kinematics of GetJointConfiguration; a difference means the cell model or TCP differs from the controller (sections 7.24, 7.25)."
    section: '7.25'
    live: false
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: GetTCPPose, id: 2, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetTCPPose, type: Response, id: 2, data: {pose: [514.401, 0, 1104.497, 180, 0, 180]}}'}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: GetTCPPose, id: 2, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetTCPPose, type: Response, id: 2, data: {pose: [474.401, 0, 1104.497, 180, 0, 180]}}'}
  - code: RP405
    symbol: goal-not-reached
    severity: error
    responsibility: controller
    rationale: "After a successful Move DelayedResponse the reported configuration should be the goal (section 7.14)."
    section: '7.14'
    live: false
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, target: pick_approach, move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
      - {dir: client, line: '{topic: GetJointConfiguration, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 3, data: {joints: [-20, 30.57, -40.72, 0, 100.15, -20]}}'}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, target: pick_approach, move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
      - {dir: client, line: '{topic: GetJointConfiguration, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 3, data: {joints: [-24.23, 30.57, -40.72, 0, 100.15, -24.23]}}'}
  - code: RP406
    symbol: linear-speed-exceeded
    severity: warning
    responsibility: controller
    rationale: "TCP speed between observed states exceeds the limit set by SetMaxLinearSpeed (section 7.8)."
    section: '7.8'
    live: false
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: SetMaxLinearSpeed, id: 2, data: {robot_name: robot1, speed: 100}}'}
      - {dir: controller, line: '{topic: SetMaxLinearSpeed, type: Response, id: 2}'}
      - {dir: client, line: '{topic: Move, id: 3, data: {robot_name: robot1, target: pick_approach, move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 3, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 3, data: {seq: 1}}', after: 2.0}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: SetMaxLinearSpeed, id: 2, data: {robot_name: robot1, speed: 1000}}'}
      - {dir: controller, line: '{topic: SetMaxLinearSpeed, type: Response, id: 2}'}
      - {dir: client, line: '{topic: Move, id: 3, data: {robot_name: robot1, target: pick_approach, move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 3, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 3, data: {seq: 1}}', after: 2.0}
  - code: RP407
    symbol: unreachable-pose
    severity: warning
    rationale: "A pose goal with no inverse-kinematics solution within joint limits will be refused by the planner (section 7.14)."
    section: '7.14'
    live: false
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, pose: [5000, 0, 400, 180, 0, 0], move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, pose: [1000, -450, 950, 180, 0, 180], move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
  - code: RP408
    symbol: unknown-target
    severity: warning
    responsibility: cell-model
    rationale: "A target neither the cell nor the session (CreateTarget/RenameTarget) defines is rejected with a *_NOT_FOUND error (sections 3.3, 7.18)."
    section: '7.17'
    live: true
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, target: pick_9, move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, target: pick_approach, move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
  - code: RP409
    symbol: suspicious-units
    severity: warning
    rationale: "Magnitudes suggest metres sent as millimetres, radians as degrees, or the reverse, for the units selected with SetUnits (sections 4, 6.3)."
    section: '4'
    live: true
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, pose: [0.6, 0.0, 0.45, 180, 0, 0], move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, pose: [1000, -450, 950, 180, 0, 180], move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
  - code: RP410
    symbol: path-not-observed
    severity: info
    responsibility: capture
    rationale: "Roadmap and planning moves choose their own path; when the capture shows only endpoints, only endpoints are checked (section 7.14)."
    section: '7.14'
    live: false
    cell: demo
    bad:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, target: pick_approach, move_type: roadmap}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
      - {dir: client, line: '{topic: GetJointConfiguration, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 3, data: {joints: [-24.23, 30.57, -40.72, 0, 100.15, -24.23]}}'}
    good:
      - {dir: client, line: '{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, -20, 0, 0, 110, 0]}}'}
      - {dir: client, line: '{topic: Move, id: 2, data: {robot_name: robot1, target: pick_approach, move_type: direct}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
      - {dir: client, line: '{topic: GetJointConfiguration, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: GetJointConfiguration, type: Response, id: 3, data: {joints: [-24.23, 30.57, -40.72, 0, 100.15, -24.23]}}'}

  # ------------------------------------------------------------ RP5xx transport and capture
  - code: RP501
    symbol: connection-reset
    severity: warning
    responsibility: client
    rationale: "A connection ended with a reset or error, or with a request still unanswered."
    section: transport
    live: true
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {event: reset, by: controller, after: 2.0}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}', after: 2.0}
      - {event: close, by: client, reason: eof}
  - code: RP502
    symbol: capture-gap
    severity: error
    rationale: "The recorder marked records as lost (queue overflow); findings around the gap are unreliable."
    section: capture
    live: false
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {event: gap, dir: controller, lines: 120}
      - {dir: client, line: '{topic: GetUnits, id: 2}'}
      - {dir: controller, line: '{topic: GetUnits, type: Response, id: 2, data: {length: mm, angle: deg}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: GetUnits, id: 2}'}
      - {dir: controller, line: '{topic: GetUnits, type: Response, id: 2, data: {length: mm, angle: deg}}'}
  - code: RP503
    symbol: incomplete-capture
    severity: warning
    rationale: "The MCAP file was not finished cleanly (no footer) and was recovered; the tail may be missing."
    section: capture
    live: false
    bad:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {event: recorder-killed}
      - {dir: client, line: '{topic: GetUnits, id: 2}'}
      - {dir: controller, line: '{topic: GetUnits, type: Response, id: 2, data: {length: mm, angle: deg}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: GetUnits, id: 2}'}
      - {dir: controller, line: '{topic: GetUnits, type: Response, id: 2, data: {length: mm, angle: deg}}'}
