# Rule catalog: the fixed contract of shared/design/rule-catalog.md (codes, symbols, severities) with rationale,
# spec section, liveness and bad/good examples. Examples use the data of rules/rapidplan-2.4.yaml.
# RP1xx: single request lines; the CRLF terminator is implied (RP101's bad line spells out its bare LF).
# RP2xx/RP3xx: conversations, lists of {dir: client|controller, line: ...} on one connection, YAML replies unless
# the conversation switches to CSV. Rules that need a cell model, timing, several connections or capture
# damage carry `kind: description` and describe the bad and good situation in words.
# Conversations that need OPERATION mode start with the same setup:
#   GetMode -> CONFIG, LoadProject (seq 1), EnterOperationMode (seq 2, connects robots; RTR holds control).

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
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}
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
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}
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
    kind: description
    bad: "client '{topic: GetMode, id: 1}' at t=0 s; controller '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}' at t=3.0 s (threshold 1 s)"
    good: "the same Response at t=0.004 s"
  - code: RP215
    symbol: csv-field-count
    severity: warning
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
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}
      - {dir: client, line: '{topic: CancelMove, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: CancelMove, type: Response, id: 3}'}
  - code: RP302
    symbol: accepted-in-wrong-mode
    severity: error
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
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}
      - {dir: client, line: '{topic: CancelMove, id: 3, data: {robot_name: robot1}}'}
      - {dir: controller, line: '{topic: CancelMove, type: Response, id: 3}'}
  - code: RP303
    symbol: mode-mismatch
    severity: warning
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
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}
      - {dir: client, line: '{topic: GetMode, id: 3}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 3, data: {mode: CONFIG}}'}
    good:
      - {dir: client, line: '{topic: GetMode, id: 1}'}
      - {dir: controller, line: '{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}'}
      - {dir: client, line: '{topic: LoadProject, id: 2, data: {project_name: cell_a}}'}
      - {dir: controller, line: '{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}'}
      - {dir: controller, line: '{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}'}
      - {dir: client, line: '{topic: EnterOperationMode, id: 20}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}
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
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}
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
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}
      - {dir: client, line: '{topic: Move, id: 4, data: {robot_name: robot1, target: pick_1}}'}
      - {dir: controller, line: '{topic: Move, type: Response, id: 4, data: {seq: 3}}'}
      - {dir: controller, line: '{topic: Move, type: DelayedResponse, id: 4, data: {seq: 3}}'}
  - code: RP305
    symbol: preset-axes-change-without-release
    severity: warning
    rationale: "ReleaseControl must be called before SetRobotPreset when the new preset changes the robot's number of axes (revision 2022/05/12)."
    section: '7.11'
    live: true
    kind: description
    bad: "cell: robot1 preset 'no_rail' has 6 axes, preset 'on_rail' has 7; in OPERATION the client sends SetRobotPreset {robot_name: robot1, preset_name: on_rail} while RTR holds control"
    good: "the client sends ReleaseControl {robot_name: robot1}, then SetRobotPreset {robot_name: robot1, preset_name: on_rail}, then AcquireControl {robot_name: robot1}"
  - code: RP306
    symbol: setting-lost-after-reload
    severity: warning
    rationale: "SetMaxLinearSpeed, SetMaxLinearAcceleration, SetAlternateLocation, SetInterruptBehavior, SetResponseType, SetUnits and scene modeling are not persistent; they must be reissued after a reload or reconnect (section 3.5)."
    section: '3.5'
    live: true
    kind: description
    bad: "SetMaxLinearSpeed {robot_name: robot1, speed: 250}; UnloadProject; LoadProject {project_name: cell_a}; EnterOperationMode; Move {robot_name: robot1, pose: [...], interp: linear} without sending SetMaxLinearSpeed again"
    good: "the same sequence with SetMaxLinearSpeed {robot_name: robot1, speed: 250} sent again after the second LoadProject"
  - code: RP307
    symbol: unsynchronized-multi-source
    severity: warning
    rationale: "Commands from several sources are not ordered between each other; per-robot order is deterministic only when each response is awaited (section 3.6)."
    section: '3.6'
    live: true
    kind: description
    bad: "connection 1 sends Move {robot_name: robot1, target: pick_1}; before its Response arrives connection 2 sends SetRobotPreset {robot_name: robot1, preset_name: gripper_open}"
    good: "connection 2 sends SetRobotPreset for robot1 only after connection 1 received the Move's DelayedResponse (or all commands for robot1 go through one connection)"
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
      - {dir: controller, line: '{topic: EnterOperationMode, type: Response, id: 20, data: {seq: 2}}'}
      - {dir: controller, line: '{topic: EnterOperationMode, type: DelayedResponse, id: 20, data: {seq: 2}}'}

  # ------------------------------------------------------------ RP4xx kinematic replay (cell model)
  - code: RP401
    symbol: joint-limit-violation
    severity: error
    rationale: "A goal, reported or interpolated configuration outside the robot's joint limits cannot be executed (section 7.14)."
    section: '7.14'
    live: false
    kind: description
    bad: "Move {robot_name: robot1, config: [0, -30, 200, 0, 45, 0], move_type: direct} where joint 3 is limited to +/-170 deg in the cell"
    good: "Move {robot_name: robot1, config: [0, -30, 60, 0, 45, 0], move_type: direct}, all joints within limits"
  - code: RP402
    symbol: collision
    severity: error
    rationale: "The reconstructed motion must be free of self and environment collision (cell obstacles plus boxes/objects added in the session, section 8)."
    section: '7.14'
    live: false
    kind: description
    bad: "AddBox {box_name: carton_1, dimensions: [400, 300, 250], pose: [600, 0, 125, 0, 0, 0]} then a direct linear Move whose path passes through the box"
    good: "the same Move after RemoveBoxes {box_names: [carton_1]}, or a path that clears the box"
  - code: RP403
    symbol: clearance-below-margin
    severity: warning
    rationale: "Minimum distance to obstacles along the motion is below the configured safety margin."
    section: '7.14'
    live: false
    kind: description
    bad: "a Move whose interpolated path passes 3 mm from the table with a 10 mm margin configured"
    good: "the same Move passing 25 mm from the table"
  - code: RP404
    symbol: tcp-pose-mismatch
    severity: error
    rationale: "GetTCPPose must agree with forward kinematics of GetJointConfiguration; a difference means the cell model or TCP differs from the controller (sections 7.24, 7.25)."
    section: '7.25'
    live: false
    kind: description
    bad: "GetJointConfiguration returns [0, -30, 60, 0, 45, 0], GetTCPPose returns a pose 40 mm from FK of that configuration (tolerance 1 mm)"
    good: "GetTCPPose within 0.2 mm / 0.05 deg of FK of the reported configuration"
  - code: RP405
    symbol: goal-not-reached
    severity: error
    rationale: "After a successful Move DelayedResponse the reported configuration should be the goal (section 7.14)."
    section: '7.14'
    live: false
    kind: description
    bad: "Move {robot_name: robot1, target: pick_1} ends with MoveResult,0,12 but the next GetJointConfiguration is 5 deg away from pick_1"
    good: "the next GetJointConfiguration matches pick_1 within tolerance"
  - code: RP406
    symbol: linear-speed-exceeded
    severity: warning
    rationale: "TCP speed between observed states exceeds the limit set by SetMaxLinearSpeed (section 7.8)."
    section: '7.8'
    live: false
    kind: description
    bad: "SetMaxLinearSpeed {robot_name: robot1, speed: 250}; two GetTCPPose replies 100 ms apart differ by 60 mm (600 mm/s)"
    good: "the same replies differ by 20 mm (200 mm/s)"
  - code: RP407
    symbol: unreachable-pose
    severity: warning
    rationale: "A pose goal with no inverse-kinematics solution within joint limits will be refused by the planner (section 7.14)."
    section: '7.14'
    live: false
    kind: description
    bad: "Move {robot_name: robot1, pose: [3000, 0, 400, 180, 0, 0]} for a robot with 1400 mm reach"
    good: "Move {robot_name: robot1, pose: [600, 0, 400, 180, 0, 0]}"
  - code: RP408
    symbol: unknown-target
    severity: warning
    rationale: "A target neither the cell nor the session (CreateTarget/RenameTarget) defines is rejected with a *_NOT_FOUND error (sections 3.3, 7.18)."
    section: '7.17'
    live: true
    kind: description
    bad: "Move {robot_name: robot1, target: pick_9} where the cell defines pick_1 and pick_2 and no CreateTarget made pick_9"
    good: "CreateTarget {robot_name: robot1, target_name: pick_9, pose: [...]} earlier in the session, then Move {robot_name: robot1, target: pick_9}"
  - code: RP409
    symbol: suspicious-units
    severity: warning
    rationale: "Magnitudes suggest metres sent as millimetres, radians as degrees, or the reverse, for the units selected with SetUnits (sections 4, 6.3)."
    section: '4'
    live: true
    kind: description
    bad: "with the default mm/deg, Move {robot_name: robot1, pose: [0.6, 0.0, 0.4, 3.14, 0, 1.57]}"
    good: "Move {robot_name: robot1, pose: [600, 0, 400, 180, 0, 90]}, or SetUnits {length: m, angle: rad} before the metre/radian pose"
  - code: RP410
    symbol: path-not-observed
    severity: info
    rationale: "Roadmap and planning moves choose their own path; when the capture shows only endpoints, only endpoints are checked (section 7.14)."
    section: '7.14'
    live: false
    kind: description
    bad: "Move {robot_name: robot1, target: place_1, move_type: roadmap} with no GetJointConfiguration samples between Response and DelayedResponse"
    good: "a direct Move (path known from the interpolation) or a roadmap Move polled with GetJointConfiguration while it runs"

  # ------------------------------------------------------------ RP5xx transport and capture
  - code: RP501
    symbol: connection-reset
    severity: warning
    rationale: "A connection ended with a reset or error, or with a request still unanswered."
    section: transport
    live: true
    kind: description
    bad: "the client sends Move, gets its Response with seq 12, and the TCP connection is reset before MoveResult arrives"
    good: "every request answered (DelayedResponse included) before an orderly FIN close"
  - code: RP502
    symbol: capture-gap
    severity: error
    rationale: "The recorder marked records as lost (queue overflow); findings around the gap are unreliable."
    section: capture
    live: false
    kind: description
    bad: "the capture holds a gap record: 120 messages of connection 1 dropped while the writer queue was full"
    good: "a capture without gap records"
  - code: RP503
    symbol: incomplete-capture
    severity: warning
    rationale: "The MCAP file was not finished cleanly (no footer) and was recovered; the tail may be missing."
    section: capture
    live: false
    kind: description
    bad: "the recorder was killed with SIGKILL; the file has no summary/footer and is read by recovery"
    good: "the recorder stopped on SIGINT and finished the file"
