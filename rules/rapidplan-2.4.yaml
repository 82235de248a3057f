# RapidPlan 2.4 ASCII API as data. Schema: docs/rules.md. Every fact carries a confidence:
#   documented = stated by the vendor for 2.4 (seed doc, or a spec/*.yaml fact marked confirmed/seed/confirmed-name-only)
#   inferred   = follows from a documented fact, or documented for another 2.x / 1.x and very likely unchanged
#   assumed    = our decision where the sources are silent (see rules/DECISIONS.md); check against a real controller
# Source keys: seed:<section> = ../shared/spec/rapidplan-2.4-ascii-api.seed.txt; robot.yaml:<source id>;
# project_scene.yaml:<source id>; architecture = ../shared/design/architecture.md.
# Structure templates found in the sources (with <value> placeholders) are quoted in `notes`, not in `examples`,
# because they are not parseable test vectors.

meta:
  api_version: '2.4'
  sources:
    seed: "shared/spec/rapidplan-2.4-ascii-api.seed.txt (2.4 page: TOC, revisions, sections 3-5; per-command tables cut off)"
    robot_yaml: "shared/spec/robot.yaml (+ robot_gaps.md): section 7 facts; early-2.x Move text (move_early), 1.x code"
    project_scene_yaml: "shared/spec/project_scene.yaml (+ project_scene_gaps.md): sections 6, 8, 9; page-history diffs S5-S8"
    architecture: "shared/design/architecture.md: 'Facts the spec does not settle' (project conventions, adopted as assumed)"
    vendor_client: "shared/spec/vendor-client-2.0-facts.md: the vendor's own 2.0 Python client (repository kevin-ur/rpc_python_manager2.0, lib/PythonASCIICommander.py = vc:PythonASCIICommander.py) and a real UR5 cell program driving a controller with it (control_ur.py = vc:control_ur.py). 2.0 facts: they raise an assumed fact to inferred, never to documented"

formation:
  max_request_bytes: {value: 2048, confidence: assumed, source: "seed:3.1",
    note: "seed: 'should be less than 2KB', longer ones are discarded and the connection closed (documented); the exact boundary (2048 = 2KB, terminator not counted) is ours"}
  terminator: {value: "\r\n", confidence: documented, source: "seed:3.1"}
  oversize_closes_connection: {value: true, confidence: documented, source: "seed:3.1"}
  string_pattern: {value: '^[A-Za-z0-9_-]+$', confidence: documented, source: "seed:3.2.1",
    note: "RapidPlan Create's naming page (version unknown) allows only 0-9 A-Z a-z _ and <=32 chars; the 2.4 API rule allows hyphens"}
  booleans:
    true: ['y', 'Y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON', '1']
    false: ['n', 'N', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off', 'OFF', '0']
    confidence: documented
    source: "seed:3.2.2"
  null_like: {value: ['null', '~', '', 'Null', 'NULL'], confidence: documented, source: "seed:3.3",
    note: "treated as ordinary strings, looked up literally, rejected with a *_NOT_FOUND error"}
  topic_case_insensitive: {value: true, confidence: documented, source: "seed:3.2.1"}
  request_types: {value: [Command], confidence: documented, source: "seed:3.2"}
  id_types: {value: [int, string], confidence: documented, source: "seed:3.2"}
  unknown_keys_ignored: {value: true, confidence: documented, source: "seed:3.2.1",
    note: "irrelevant or malformed optional keys are ignored and the default is used"}
  invalid_optional_value_rejects: {value: true, confidence: documented, source: "seed:3.2.1"}
  out_of_range_rejects: {value: true, confidence: documented, source: "seed:3.2.1"}

conventions:
  csv_feedback_suffix: {value: Feedback, confidence: documented, source: "seed:3.3"}
  csv_delayed_suffix: {value: Result, confidence: inferred, source: "seed:1 revision 2022/05/12",
    note: "documented only for CreateTarget (CreateTargetResult); 1.x used MoveResult; generalised to every topic"}
  seq_in_yaml: {value: data.seq, confidence: inferred, source: "architecture; vc:PythonASCIICommander.py (reads data.seq of the Response)"}
  seq_in_csv: {value: last field, confidence: inferred, source: "vc:PythonASCIICommander.py",
    note: "the vendor client reads the seq from the last field of a reply with more than two fields; for replies whose only field is the seq this is also the first field after the code"}
  yaml_success_has_no_error_key: {value: true, confidence: inferred, source: "architecture; vc:PythonASCIICommander.py (no error key means code 0)",
    note: "seed: the error key is optional and present 'if a problem has occurred'; vendor example success reply '{topic: ClearFaults,type: Response}' has none"}
  yaml_error_has_no_data: {value: true, confidence: documented, source: "seed:3.3", note: "'If an error occurs, data will not be returned.'"}
  csv_error_has_no_fields: {value: true, confidence: assumed,
    note: "a refused request's immediate CSV Response is 'Topic,code' only (no seq announced, no results); RP215 counts fields on code 0 replies only. A failed Feedback or DelayedResponse keeps its seq ('MoveResult,2002,12'): seed 3.3, both responses carry the seq"}
  error_delayed_keeps_seq: {value: true, confidence: documented, source: "seed:3.3",
    note: "'Both the immediate and delayed responses will have a globally unique sequence number'. YAML: data: {seq: N} beside the error (the seq is the pairing key, not returned data: RP216 ignores it)"}
  reply_kind_csv: {value: "a reply that starts with '{' is YAML, anything else CSV; a Feedback names 'Feedback' in its first field", confidence: inferred, source: "vc:PythonASCIICommander.py"}
  csv_always_has_code: {value: true, confidence: documented, source: "seed:3.3"}
  csv_omits_id: {value: true, confidence: documented, source: "seed:3.3"}
  yaml_echoes_id: {value: true, confidence: documented, source: "seed:3.2"}
  yaml_reply_colon_without_space: {value: true, confidence: documented, source: "project_scene.yaml:S6 (Q1)",
    note: "vendor example 'error: {code:1004,msg:FAILED_TO_CLEAR_FAULTS}'; the reply parser accepts 'code:N' and 'code: N'"}
  default_response_type: {value: yaml, confidence: documented, source: "seed:3.3"}
  response_type_scope: {value: connection, confidence: documented, source: "seed:6.1",
    note: "per client socket; set_ip_default makes it the default for later sockets from the same IP while that IP keeps one connection open"}
  default_units: {value: {length: mm, angle: deg}, confidence: documented, source: "seed:4"}
  default_port: {value: 9999, confidence: inferred, source: "project_scene.yaml:S10 (1.x), S12 (2.9 secondary)"}
  seq_globally_unique: {value: true, confidence: documented, source: "seed:3.3"}
  mode_change_at_completion: {value: true, confidence: assumed, source: architecture,
    note: "a mode change takes effect at the DelayedResponse if the Response announced a seq, else at the Response; a refused command changes nothing"}
  canceled_move_delayed_code: {value: 2002, confidence: assumed,
    note: "a Move/CombinedMove stopped by CancelMove ends with its DelayedResponse carrying CANCELED_BY_USER (1.x code)"}
  moves_queue_per_robot: {value: true, confidence: assumed, source: "seed:7.13 (title only)",
    note: "Move/CombinedMove sent while a robot moves are queued per robot (7.13 'Queueing Moves'), not refused; CancelMove also drops the robot's queue"}

modes:
  - {name: CONFIG, confidence: inferred, source: "seed:6.4 (Config mode) + project_scene.yaml:S11 wire string (1.x)"}
  - {name: OPERATION, confidence: inferred, source: "seed:6.4 + revision 2022/05/12 'OPERATION mode' + S11"}
  - {name: FAULT, confidence: inferred, source: "seed:6.4 + S11"}
  - {name: CALIBRATION, confidence: assumed, source: "seed:6.4 names Calibration mode; wire string not seen",
     note: "no 2.4 command enters it through this API (Calibrate is outside the 2.4 TOC); treated like CONFIG for queries only"}

error_codes:
  - {code: 0, name: SUCCESS, confidence: documented, source: "seed:3.3"}
  - {code: 1001, name: RTR_SERVER_ERROR, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 1002, name: ROBOT_STATE_ERROR, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 1003, name: CONNECTION_ERROR, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 1004, name: FAILED_TO_CLEAR_FAULTS, confidence: documented, source: "project_scene.yaml:S6 ClearFaults example"}
  - {code: 1005, name: MPA_ERROR, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2001, name: SERVER_NOT_IN_OPERATION_MODE, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2002, name: CANCELED_BY_USER, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2003, name: ARGUMENTS_INVALID, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2004, name: SERVER_NOT_IN_CONFIG_MODE, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2005, name: RAPID_SENSE_LOAD_ERROR, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2006, name: BEGIN_OPERATION_MODE_TIMEOUT, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2007, name: CANNOT_CALL_OFFROAD_WHILE_MOVING, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2008, name: RAPID_SENSE_NOT_IN_RUN_MODE, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2009, name: CHANGE_WORK_STATE_INVALID_WHILE_IN_MOTION, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2010, name: PROJECT_ALREADY_EXISTS, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2011, name: PROJECT_IN_HANDOFF_MODE, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2012, name: PROJECT_NOT_IN_HANDOFF_MODE, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 2101, name: NO_PROJECT_LOADED, confidence: assumed, note: "our code: a command needing a project sent with none loaded (no 1.x/2.x code known)"}
  - {code: 2102, name: ROBOT_NOT_CONNECTED, confidence: assumed, note: "our code: robot command while the robot controller is not connected"}
  - {code: 2103, name: ROBOT_NOT_IN_CONTROL, confidence: assumed, note: "our code: move while RTR does not hold control (after ReleaseControl)"}
  - {code: 2104, name: SERVER_IN_FAULT_MODE, confidence: assumed, note: "our code: a non-query command refused in FAULT mode"}
  - {code: 2105, name: ROBOT_NOT_ACTIVE, confidence: assumed, note: "our code: command for a robot removed by DeactivateRobot"}
  - {code: 3001, name: DECONFLICTION_GROUP_NOT_FOUND, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 3002, name: PROJECT_NOT_FOUND, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 3003, name: WORK_STATE_NOT_FOUND, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 3004, name: PROJECT_LOAD_IN_PROGRESS, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 3005, name: PROJECT_CANNOT_RUN_SIMULATED_HW, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 3006, name: DECONF_GROUP_HAS_NO_PROJECTS, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)", note: "the 1.x Python client spells it DECONFLICTION_GROUP_HAS_NO_PROJECTS"}
  - {code: 3007, name: VOXEL_REGION_NOT_VERIFIED, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 3008, name: OTHER_DECONFLICTION_GROUP_ALREADY_LOADED, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 3009, name: DECONF_GROUP_NOT_LOADED, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 3101, name: ROBOT_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "name follows the documented *_NOT_FOUND pattern; number is ours"}
  - {code: 3102, name: TARGET_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "number is ours"}
  - {code: 3103, name: PRESET_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "number is ours"}
  - {code: 3104, name: FRAME_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "number is ours"}
  - {code: 3105, name: BOX_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "number is ours"}
  - {code: 3106, name: OBJECT_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "number is ours"}
  - {code: 3107, name: OBJECT_STATE_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "number is ours"}
  - {code: 3108, name: CONNECTION_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "roadmap connection (RemoveConnection); number is ours"}
  - {code: 3109, name: AXIS_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "external_axes name unknown; number is ours"}
  - {code: 3110, name: MODEL_NOT_FOUND, confidence: assumed, source: "seed:3.3 (*_NOT_FOUND pattern)", note: "AddObject model unknown; number is ours"}
  - {code: 3111, name: NAME_ALREADY_EXISTS, confidence: assumed, note: "CreateTarget/RenameTarget/AddFrame/AddBox/AddObject with a name already in use; number is ours"}
  - {code: 4001, name: NO_COLLISION_FREE_PATH, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4002, name: NO_CONFIG_WITHIN_TOL_TO_GOAL, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4003, name: NO_IK_SOLUTION_WITHIN_TOL_TO_ROADMAP, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4004, name: HUB_NOT_IN_ROADMAP, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4005, name: START_CONFIG_NOT_WITHIN_TOL_TO_ROADMAP, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4006, name: REPLAN_ATTEMPTS_EXCEEDED, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4007, name: ALREADY_EXECUTING_A_GOAL, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4008, name: OG_READ_FAILURE, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4009, name: PATH_PLANNING_TIMEOUT, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)",
     note: "the older 1.x Python list uses 6001 for the same name; 6001 is left out so names stay unique"}
  - {code: 4010, name: INVALID_START_END_INDEX, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 4023, name: DEADLOCK_RESOLUTION_FAILED, confidence: inferred, source: "robot.yaml:olp_alt",
     note: "code seen on a vendor Process Simulate connector page (automatic deadlock resolution failed); the name is ours"}
  - {code: 5001, name: CAMERA_ERROR, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 7001, name: COMMAND_CONFLICT, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  - {code: 7002, name: TRAJECTORY_INVALID_IK, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}

error_policy:
  invalid_argument: {value: 2003, confidence: assumed, note: "ARGUMENTS_INVALID (1.x) for wrong type, bad enum, bad boolean, bad characters"}
  out_of_range: {value: 2003, confidence: assumed}
  missing_argument: {value: 2003, confidence: assumed}
  unsupported_combination: {value: 2003, confidence: assumed}
  unknown_topic: {value: 2003, confidence: assumed, note: "the 1.x code list has no 'unknown command' code; reply topic echoes the request's topic"}
  invalid_request_type: {value: 2003, confidence: assumed}
  not_inline_yaml: {value: 2003, confidence: assumed, note: "reply topic is empty in that case (simulator: topic 'Unknown')"}
  not_in_operation_mode: {value: 2001, confidence: inferred, source: "project_scene.yaml:modes.gating_error_codes"}
  not_in_config_mode: {value: 2004, confidence: inferred, source: "project_scene.yaml:modes.gating_error_codes"}
  in_fault: {value: 2104, confidence: assumed}
  no_project_loaded: {value: 2101, confidence: assumed}
  robot_not_connected: {value: 2102, confidence: assumed}
  no_control: {value: 2103, confidence: assumed}
  robot_not_active: {value: 2105, confidence: assumed}
  robot_not_found: {value: 3101, confidence: assumed}
  target_not_found: {value: 3102, confidence: assumed}
  preset_not_found: {value: 3103, confidence: assumed}
  frame_not_found: {value: 3104, confidence: assumed}
  box_not_found: {value: 3105, confidence: assumed}
  object_not_found: {value: 3106, confidence: assumed}
  object_state_not_found: {value: 3107, confidence: assumed}
  connection_not_found: {value: 3108, confidence: assumed}
  axis_not_found: {value: 3109, confidence: assumed}
  model_not_found: {value: 3110, confidence: assumed}
  project_not_found: {value: 3002, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  name_already_exists: {value: 3111, confidence: assumed}
  project_load_in_progress: {value: 3004, confidence: inferred}
  already_executing: {value: 4007, confidence: assumed, note: "1.x ALREADY_EXECUTING_A_GOAL; in 2.4 moves queue, so used only for non-queueable work (a second LoadProject/GenerateInterlockData while one runs)"}
  canceled_by_user: {value: 2002, confidence: inferred, source: "robot.yaml:rtr_examples_cs (1.x)"}
  clear_faults_failed: {value: 1004, confidence: documented, source: "project_scene.yaml:S6"}
  enter_operation_timeout: {value: 2006, confidence: inferred}
  no_path: {value: 4001, confidence: inferred}

commands:

  # ---------------------------------------------------------------- 6 Project
  SetResponseType:
    section: '6.1'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: response_type, type: enum, required: true, allowed: [csv, yaml], aliases: {'0': csv, '1': yaml},
         confidence: inferred, source: "project_scene.yaml:S5", note: "values and integer aliases documented; 'required' inferred (not marked optional)"}
      - {key: set_ip_default, type: bool, required: false, default: false, confidence: documented, default_confidence: assumed,
         source: "project_scene.yaml:S5; seed:1 revisions 2022/04/08, 2022/05/04", note: "true: also the default for NEW sockets from this client IP"}
    seq: {value: false, confidence: documented, source: "project_scene.yaml:S5"}
    feedback: {value: false, confidence: documented}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: documented, source: "project_scene.yaml:S5 examples"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed,
      note: "a per-connection formatting setting, not controller state: accepted in every mode (also FAULT, so a client can switch to CSV first thing)"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: SetResponseType,data: {response_type: csv}}', valid: true, source: "project_scene.yaml:S5"}
      - {kind: yaml_response, text: '{topic: SetResponseType,type: Response}', source: "project_scene.yaml:S5"}
      - {kind: csv_response, text: 'SetResponseType,0', source: "project_scene.yaml:S5", note: "already CSV: the reply to the switch uses the new format (inferred)"}
      - {kind: request, text: '{topic: SetResponseType, id: 1, data: {response_type: yaml, set_ip_default: no}}', valid: true}
      - {kind: request, text: '{topic: SetResponseType, id: 1, data: {response_type: 0}}', valid: true}
      - {kind: request, text: '{topic: SetResponseType, data: {response_type: json}}', valid: false, violation: invalid-argument-value}
      - {kind: request, text: '{topic: SetResponseType, data: {type: csv}}', valid: false, violation: missing-required-argument}
    notes: "Structure (S5): '{topic: SetResponseType,data: {response_type: <value>, set_ip_default: <value>}}'. The reply to the request that switches the format is already in the new format (inferred from the vendor CSV example)."

  GetUnits:
    section: '6.2'
    group: project
    since: '2.4'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: inferred}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [length, angle], csv_fields: [length, angle], confidence: assumed,
        note: "unit names as SetUnits' canonical text values (mm, deg), not the integer codes"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [project_loaded], confidence: assumed, source: "seed:6.2", note: "seed: 'show the units used by the loaded project'"}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetUnits}', valid: true, source: "project_scene.yaml:S5 (structure line)"}
      - {kind: request, text: '{topic: getunits, id: q1}', valid: true}
      - {kind: yaml_response, text: '{topic: GetUnits, type: Response, id: q1, data: {length: mm, angle: deg}}'}
      - {kind: csv_response, text: 'GetUnits,0,mm,deg'}
    notes: "New in 2.4 (revision 2023/06/13)."

  SetUnits:
    section: '6.3'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: length, type: enum, required: false, default: mm, allowed: [m, cm, mm, ft, in],
         aliases: {'0': m, meter: m, '1': cm, centimeter: cm, '2': mm, millimeter: mm, '3': ft, foot: ft, '4': in, inch: in},
         confidence: documented, default_confidence: inferred, source: "project_scene.yaml:S5; vc:PythonASCIICommander.py (integer codes: length 0 m, 1 cm, 2 mm, 3 ft, 4 in; angle 0 rad, 1 deg; default mm and deg)",
         note: "optional (assumed): an omitted key takes the default per seed 3.2.1, i.e. mm. The vendor alias lists end in a trailing comma; plurals (meters...) may also be accepted"}
      - {key: angle, type: enum, required: false, default: deg, allowed: [rad, deg],
         aliases: {'0': rad, rads: rad, radian: rad, '1': deg, degs: deg, degree: deg, degrees: deg, "\u00b0": deg},
         confidence: documented, default_confidence: inferred, source: "project_scene.yaml:S5; vc:PythonASCIICommander.py (integer codes: length 0 m, 1 cm, 2 mm, 3 ft, 4 in; angle 0 rad, 1 deg; default mm and deg)",
         note: "the documented alias '\u00b0' is not ASCII, so sending it also triggers RP117 (contradiction in the vendor doc)"}
      - {key: set_ip_default, type: bool, required: false, default: false, confidence: documented, default_confidence: assumed,
         source: "project_scene.yaml:S5"}
    seq: {value: false, confidence: documented, source: "project_scene.yaml:S5"}
    feedback: {value: false, confidence: documented}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: inferred, source: "project_scene.yaml:S5 (acknowledge only)"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "per-connection setting, like SetResponseType"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5", note: "a reloaded project starts again from mm/deg"}
    examples:
      - {kind: request, text: '{topic: SetUnits, id: 2, data: {length: m, angle: rad}}', valid: true}
      - {kind: request, text: '{topic: SetUnits, id: 2, data: {length: 2, angle: 1, set_ip_default: off}}', valid: true}
      - {kind: yaml_response, text: '{topic: SetUnits, type: Response, id: 2}'}
      - {kind: csv_response, text: 'SetUnits,0'}
      - {kind: request, text: '{topic: SetUnits, data: {length: yards}}', valid: false, violation: invalid-argument-value}
    notes: "Structure (S5): '{topic: SetUnits,data: {length: <value>,angle: <value>, set_ip_default: <value>}}'. The vendor example request is cut off."

  GetMode:
    section: '6.4'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: inferred}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [mode], csv_fields: [mode], confidence: assumed, source: architecture,
        note: "values are the wire strings of `modes` (CONFIG, OPERATION, FAULT, CALIBRATION); 1.x replied 'GetMode,0,CONFIG'"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "must work in every mode to be useful"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetMode}', valid: true}
      - {kind: request, text: '{topic: GetMode, type: Command, id: 3}', valid: true}
      - {kind: yaml_response, text: '{topic: GetMode, type: Response, id: 3, data: {mode: CONFIG}}'}
      - {kind: csv_response, text: 'GetMode,0,CONFIG', source: "project_scene.yaml:legacy_1x_examples (1.x session; same shape adopted)"}
      - {kind: csv_response, text: 'GetMode,0,OPERATION', source: "project_scene.yaml:legacy_1x_examples"}
      - {kind: csv_response, text: 'GetMode,0,FAULT', source: "project_scene.yaml:legacy_1x_examples"}
      - {kind: request, text: '{topic: GetMode, type: Query}', valid: false, violation: invalid-request-type}
    notes: "Argument Description: None (seed). States: Config, Operation, Calibration, Fault (seed 6.4)."

  ClearFaults:
    section: '6.5'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: reset_connection, type: bool, required: false, default: true, confidence: documented, source: "project_scene.yaml:S6",
         note: "since 2.3. true: reconnect to the robot controllers after recovery; false: send Connect before EnterOperationMode"}
    seq: {value: false, confidence: documented, source: "project_scene.yaml:S6 (single response)"}
    feedback: {value: false, confidence: documented}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: inferred, source: "project_scene.yaml:S6 examples (YAML); CSV inferred"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed,
      note: "accepted in every mode; outside FAULT it is a no-op (code 0, mode unchanged). In FAULT it moves to CONFIG (documented) or fails with 1004"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: ClearFaults}', valid: true, source: "project_scene.yaml:S6"}
      - {kind: yaml_response, text: '{topic: ClearFaults,type: Response}', source: "project_scene.yaml:S6"}
      - {kind: yaml_response, text: '{topic: ClearFaults,type: Response,error: {code:1004,msg:FAILED_TO_CLEAR_FAULTS}}', source: "project_scene.yaml:S6",
         note: "no space after the inner colons (vendor quirk Q1)"}
      - {kind: csv_response, text: 'ClearFaults,0', source: "project_scene.yaml:legacy_1x_examples (1.x)"}
      - {kind: csv_response, text: 'ClearFaults,1004'}
      - {kind: request, text: '{topic: ClearFaults, id: 9, data: {reset_connection: no}}', valid: true}
      - {kind: request, text: '{topic: ClearFaults, data: {reset_connection: maybe}}', valid: false, violation: invalid-boolean}
    notes: "Structure (S6): '{topic: ClearFaults, data: {reset_connection: <value>}}'. FAULT -> CONFIG when all faults clear (documented)."

  LoadProject:
    section: '6.6'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: project_name, type: name, required: true, confidence: inferred, source: "project_scene.yaml:S6", note: "a project installed on the controller; not marked optional"}
      - {key: upgrade, type: bool, required: false, default: true, confidence: documented, source: "project_scene.yaml:S6; seed:1 revision 2023/04/03"}
    seq: {value: true, confidence: documented, source: "seed:3.3 (LoadProject named as a DelayedResponse command)"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed, source: architecture}
      DelayedResponse: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed, source: architecture, note: "CSV topic LoadProjectResult"}
    modes: {value: [CONFIG], confidence: assumed, source: "project_scene.yaml:modes_guess (1.x code 2004)"}
    requires: {value: [], confidence: assumed, note: "loading while a project is loaded replaces it"}
    persisted: {value: false, confidence: inferred, note: "the start-up project is stored by SetDefaultProject instead"}
    examples:
      - {kind: request, text: '{topic: LoadProject, id: 4, data: {project_name: cell_a}}', valid: true}
      - {kind: request, text: '{topic: LoadProject, id: 4, data: {project_name: cell-a, upgrade: FALSE}}', valid: true}
      - {kind: yaml_response, text: '{topic: LoadProject, type: Response, id: 4, data: {seq: 1}}'}
      - {kind: yaml_response, text: '{topic: LoadProject, type: DelayedResponse, id: 4, data: {seq: 1}}'}
      - {kind: yaml_response, text: '{topic: LoadProject, type: Response, id: 4, error: {code: 3002, msg: PROJECT_NOT_FOUND}}'}
      - {kind: csv_response, text: 'LoadProject,0,1'}
      - {kind: csv_response, text: 'LoadProjectResult,0,1'}
      - {kind: request, text: '{topic: LoadProject, data: {upgrade: yes}}', valid: false, violation: missing-required-argument}
      - {kind: request, text: '{topic: LoadProject, data: {project_name: my project}}', valid: false, violation: invalid-string-characters}
      - {kind: request, text: '{topic: LoadProject, data: {project_name: NULL}}', valid: true, violation: null-like-string, note: "accepted by the formation rules (a warning, not a rejection)"}
    notes: "Structure (S6): '{topic: LoadProject,data: {project_name: <value>, upgrade: <value>}}'."

  GetLoadedProject:
    section: '6.7'
    group: project
    since: '2.2'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [project_name], csv_fields: [project_name], confidence: assumed, note: "empty string when no project is loaded (assumed)"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetLoadedProject, id: 5}', valid: true}
      - {kind: yaml_response, text: '{topic: GetLoadedProject, type: Response, id: 5, data: {project_name: cell_a}}'}
      - {kind: csv_response, text: 'GetLoadedProject,0,cell_a'}

  UnloadProject:
    section: '6.8'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed, source: "project_scene.yaml:modes_guess"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: UnloadProject, id: 6}', valid: true}
      - {kind: yaml_response, text: '{topic: UnloadProject, type: Response, id: 6}'}
      - {kind: csv_response, text: 'UnloadProject,0'}

  SetDefaultProject:
    section: '6.9'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: project_name, type: name, required: false, confidence: documented, source: "seed:1 revisions 2022/12/03, 2023/03/24",
         note: "optional since 2.3; omitting it clears the default project"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed, note: "a controller configuration change"}
    requires: {value: [], confidence: assumed}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: SetDefaultProject, id: 7, data: {project_name: cell_a}}', valid: true}
      - {kind: request, text: '{topic: SetDefaultProject, id: 8}', valid: true, note: "clears the default project"}
      - {kind: yaml_response, text: '{topic: SetDefaultProject, type: Response, id: 7}'}
      - {kind: csv_response, text: 'SetDefaultProject,0'}

  EnterOperationMode:
    section: '6.10'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: connect, type: bool, required: false, default: true, confidence: documented, type_confidence: assumed, default_confidence: assumed,
         source: "seed:1 revision 2023/06/12; architecture", note: "since 2.4: connect the project's robots first unless connect: false (then they must already be connected)"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py",
      note: "the vendor client expects no DelayedResponse for EnterOperationMode; it waits up to 60 s for the immediate Response instead"}
    slow_response_s: {value: 60, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "connecting many robots can take a while: the vendor client waits 60 s"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: inferred, source: "vc:PythonASCIICommander.py", note: "mode becomes OPERATION when this arrives with code 0"}
    modes: {value: [CONFIG], confidence: inferred, source: "project_scene.yaml:EnterOperationMode (1.x BeginOperationMode CONFIG->OPERATION)"}
    requires: {value: [project_loaded], confidence: assumed,
      note: "with connect: false also robot_connected (documented via ClearFaults: Connect needed before EnterOperationMode after reset_connection: false)"}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: EnterOperationMode, id: 10}', valid: true}
      - {kind: request, text: '{topic: EnterOperationMode, id: 11, data: {connect: false}}', valid: true}
      - {kind: yaml_response, text: '{topic: EnterOperationMode, type: Response, id: 10}'}
      - {kind: csv_response, text: 'EnterOperationMode,0'}
      - {kind: csv_response, text: 'EnterOperationMode,2004'}
      - {kind: request, text: '{topic: EnterOperationMode, data: {connect: sure}}', valid: false, violation: invalid-boolean}
    notes: "1.x name: BeginOperationMode (1.x CSV reply 'BeginOperationMode,0,OPERATION')."

  EnterConfigurationMode:
    section: '6.11'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [OPERATION], confidence: inferred, source: "project_scene.yaml:EnterConfigurationMode (1.x EndOperationMode)", note: "refused with 2001 elsewhere (assumed)"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: EnterConfigurationMode, id: 12}', valid: true}
      - {kind: yaml_response, text: '{topic: EnterConfigurationMode, type: Response, id: 12}'}
      - {kind: csv_response, text: 'EnterConfigurationMode,0'}
    notes: "Robot motion in progress is stopped; robots stay connected (assumed)."

  Shutdown:
    section: '6.12'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed, note: "refused while robots are in OPERATION; its 'fault codes' (revision 2023/03/28) were not recovered"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: Shutdown, id: 13}', valid: true}
      - {kind: yaml_response, text: '{topic: Shutdown, type: Response, id: 13}'}
      - {kind: csv_response, text: 'Shutdown,0'}
    notes: "The controller closes all connections after the Response (assumed)."

  UserLog:
    section: '6.13'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: message, type: text, required: true, confidence: assumed,
         note: "a text argument with its own allowed character set exists (revision 2022/12/03); the key name is ours"}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "writes the controller log only; useful while faulted"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: UserLog, id: 14, data: {message: "cycle 12 start"}}', valid: true}
      - {kind: yaml_response, text: '{topic: UserLog, type: Response, id: 14}'}
      - {kind: csv_response, text: 'UserLog,0'}

  BeginInterlockRecording:
    section: '6.14'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [OPERATION], confidence: assumed, note: "records the motion that follows"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: BeginInterlockRecording, id: 15}', valid: true}
      - {kind: yaml_response, text: '{topic: BeginInterlockRecording, type: Response, id: 15}'}
      - {kind: csv_response, text: 'BeginInterlockRecording,0'}
    notes: "Documented 2022/05/02 (2.1 revisions); arguments unknown."

  GenerateInterlockData:
    section: '6.15'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: true, confidence: assumed, source: "project_scene.yaml:seq_guess", note: "generating data from a recording is long-running"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed}
      DelayedResponse: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed, note: "after BeginInterlockRecording"}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: GenerateInterlockData, id: 16}', valid: true}
      - {kind: yaml_response, text: '{topic: GenerateInterlockData, type: Response, id: 16, data: {seq: 3}}'}
      - {kind: csv_response, text: 'GenerateInterlockData,0,3'}
      - {kind: csv_response, text: 'GenerateInterlockDataResult,0,3'}

  # ---------------------------------------------------------------- 7 Robot
  ActivateRobots:
    section: '7.1'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_names, type: names, required: true, confidence: assumed, note: "the argument naming the robots was not found; a list of robot names is ours"}
      - {key: project_name, type: name, required: false, confidence: documented, type_confidence: assumed,
         source: "robot.yaml:doc24 revision 2023/03/24", note: "since 2.3 (revision spells the command 'ActivateRobot')"}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed, note: "changes which part of the project is in use"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: true, confidence: assumed, note: "listed in neither 3.5 list; it undoes DeactivateRobot, which is stored on disk"}
    examples:
      - {kind: request, text: '{topic: ActivateRobots, id: 20, data: {robot_names: [robot1, robot2]}}', valid: true}
      - {kind: yaml_response, text: '{topic: ActivateRobots, type: Response, id: 20}'}
      - {kind: csv_response, text: 'ActivateRobots,0'}
      - {kind: request, text: '{topic: ActivateRobots, data: {robot_names: [robot 1]}}', valid: false, violation: invalid-string-characters}

  DeactivateRobot:
    section: '7.2'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed, note: "project-wide robot key robot_name (architecture)"}
      - {key: treat_as_obstacle, type: bool, required: false, default: true, confidence: documented, type_confidence: assumed, default_confidence: assumed,
         source: "robot.yaml:doc24 revision 2023/03/24", note: "'different key values' since 2.3 read as the boolean spellings; default true: a switched-off robot still occupies space"}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: DeactivateRobot, id: 21, data: {robot_name: robot2, treat_as_obstacle: Y}}', valid: true}
      - {kind: yaml_response, text: '{topic: DeactivateRobot, type: Response, id: 21}'}
      - {kind: csv_response, text: 'DeactivateRobot,0'}
      - {kind: request, text: '{topic: DeactivateRobot, data: {robot_name: robot2, treat_as_obstacle: 2}}', valid: false, violation: invalid-boolean}

  Connect:
    section: '7.3'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: workcell_preset, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: robot_name, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "omitted: every active robot"}
    args_complete: {value: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "no DelayedResponse; the client waits up to 60 s for the Response"}
    slow_response_s: {value: 60, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "connecting many robots can take a while"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed, source: "robot.yaml:Connect notes (guess)", note: "OPERATION needs robots already connected"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: Connect, id: 22}', valid: true}
      - {kind: yaml_response, text: '{topic: Connect, type: Response, id: 22}'}
      - {kind: yaml_response, text: '{topic: Connect, type: Response, id: 22, error: {code: 1003, msg: CONNECTION_ERROR}}'}
      - {kind: csv_response, text: 'Connect,0'}
      - {kind: request, text: '{data: {}, topic: Connect}', valid: true, source: "vc:PythonASCIICommander.py (empty data)"}
    notes: "Optional workcell_preset and robot_name (vendor 2.0 client); without them it connects every active robot of the loaded project. Needed before EnterOperationMode after ClearFaults with reset_connection: false (documented, S6)."

  Disconnect:
    section: '7.4'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "omitted: every robot"}
    args_complete: {value: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: inferred, source: "vc:PythonASCIICommander.py", note: "succeeds only in CONFIG mode; robots return to Initialized"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: Disconnect, id: 23}', valid: true}
      - {kind: yaml_response, text: '{topic: Disconnect, type: Response, id: 23}'}
      - {kind: csv_response, text: 'Disconnect,0'}
    notes: "Optional robot_name (vendor 2.0 client): all robots unless one is named."

  AcquireControl:
    section: '7.5'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: preset_name, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "preset to use from here on (omitted: the active one)"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [OPERATION], confidence: assumed, note: "hand-over between RTR and the robot program happens while operating (1.x practice)"}
    requires: {value: [project_loaded, robot_connected], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: AcquireControl, id: 24, data: {robot_name: robot1}}', valid: true}
      - {kind: yaml_response, text: '{topic: AcquireControl, type: Response, id: 24}'}
      - {kind: csv_response, text: 'AcquireControl,0'}
      - {kind: request, text: '{topic: AcquireControl, data: {robot: robot1}}', valid: false, violation: missing-required-argument}
    notes: "Robots are under RTR control after EnterOperationMode (assumed); AcquireControl takes it back after ReleaseControl."

  ReleaseControl:
    section: '7.6'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: preset_name, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "preset to use from here on (omitted: the active one)"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [OPERATION], confidence: assumed}
    requires: {value: [project_loaded, robot_connected], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: ReleaseControl, id: 25, data: {robot_name: robot1}}', valid: true}
      - {kind: yaml_response, text: '{topic: ReleaseControl, type: Response, id: 25}'}
      - {kind: csv_response, text: 'ReleaseControl,0'}
    notes: "Must precede SetRobotPreset when the new preset changes the axis count (documented, revision 2022/05/12)."

  SetMaxLinearAcceleration:
    section: '7.7'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed}
      - {key: acceleration, type: float, required: false, units: mm/s^2, confidence: assumed,
         note: "value key, units and maximum not recovered (a maximum exists: corrected 2022/06/17); required unless reset is true"}
      - {key: reset, type: bool, required: false, default: false, confidence: inferred, default_confidence: assumed,
         source: "robot.yaml:doc24 revision 2022/06/14", note: "'reset flag' named by the revision; spelling reset is ours; true restores the robot's default limit"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: SetMaxLinearAcceleration, id: 26, data: {robot_name: robot1, acceleration: 2000}}', valid: true}
      - {kind: request, text: '{topic: SetMaxLinearAcceleration, id: 27, data: {robot_name: robot1, reset: true}}', valid: true}
      - {kind: yaml_response, text: '{topic: SetMaxLinearAcceleration, type: Response, id: 26}'}
      - {kind: csv_response, text: 'SetMaxLinearAcceleration,0'}
      - {kind: request, text: '{topic: SetMaxLinearAcceleration, data: {robot_name: robot1, acceleration: fast}}', valid: false, violation: invalid-argument-value}

  SetMaxLinearSpeed:
    section: '7.8'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed}
      - {key: speed, type: float, required: false, units: mm/s, confidence: assumed,
         note: "TCP speed cap (not Move's 0.01-1.0 fraction); key, units and range not recovered; required unless reset is true"}
      - {key: reset, type: bool, required: false, default: false, confidence: inferred, default_confidence: assumed,
         source: "robot.yaml:doc24 revision 2022/06/14"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: SetMaxLinearSpeed, id: 28, data: {robot_name: robot1, speed: 250}}', valid: true}
      - {kind: yaml_response, text: '{topic: SetMaxLinearSpeed, type: Response, id: 28}'}
      - {kind: csv_response, text: 'SetMaxLinearSpeed,0'}
      - {kind: request, text: '{topic: SetMaxLinearSpeed, data: {robot_name: robot1, speed: 250, reset: 1, rest: 0}}', valid: true, violation: unknown-argument, note: "accepted by the formation rules (a warning, not a rejection)"}

  SetAlternateLocation:
    section: '7.9'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: enabled, type: bool, required: false, default: true, confidence: inferred, default_confidence: assumed, source: "vc:PythonASCIICommander.py",
         note: "the vendor client always sends it; whether it may be omitted is not known"}
      - {key: target_name, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "the alternate location (enabled, mode 0): target_name or pose"}
      - {key: pose, type: pose, required: false, units: 'mm, deg', confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: target, type: name, required: false, confidence: assumed, note: "our earlier spelling of the alternate location, kept so old programs are not called wrong; the vendor client says target_name"}
      - {key: mode, type: enum, required: false, default: '0', allowed: ['0', '1'], confidence: documented, default_confidence: assumed,
         source: "robot.yaml:doc24 revision 2022/04/08", note: "values 0 and 1 appear in the revision text (0 with complete_move 1, or 1: uses SetInterruptBehavior's timeout); 2.5 adds multirobot"}
      - {key: timeout, type: float, required: false, units: s, confidence: documented, type_confidence: assumed,
         source: "robot.yaml:doc24 revision 2023/03/24", note: "since 2.3; default not recovered"}
      - {key: complete_move, type: bool, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "optional only when disabled (vendor client)"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: SetAlternateLocation, id: 29, data: {robot_name: robot1, target: wait_1, mode: 1}}', valid: true}
      - {kind: yaml_response, text: '{topic: SetAlternateLocation, type: Response, id: 29}'}
      - {kind: csv_response, text: 'SetAlternateLocation,0'}
      - {kind: request, text: '{topic: SetAlternateLocation, data: {robot_name: robot1, target: wait_1, mode: 3}}', valid: false, violation: invalid-argument-value}
      - {kind: request, text: '{data: {enabled: true, mode: 0, robot_name: UR5, target_name: home}, topic: SetAlternateLocation}', valid: true, source: "vc:PythonASCIICommander.py (dialect)"}

  SetInterruptBehavior:
    section: '7.10'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: timeout, type: float, required: false, default: 30.0, units: s, confidence: documented, type_confidence: inferred, default_confidence: inferred,
         source: "robot.yaml:doc24 revision 2022/04/08; vc:PythonASCIICommander.py (a project's default is 30)", note: "also the alternate-location timeout"}
      - {key: max_replans, type: int, required: false, default: 10, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "a project's default is 10"}
      - {key: complete_move, type: bool, required: false, confidence: documented, type_confidence: assumed,
         source: "robot.yaml:doc24 revision 2022/04/08", note: "value 1 appears in the revision text"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: SetInterruptBehavior, id: 30, data: {robot_name: robot1, timeout: 2.5, complete_move: 1}}', valid: true}
      - {kind: yaml_response, text: '{topic: SetInterruptBehavior, type: Response, id: 30}'}
      - {kind: csv_response, text: 'SetInterruptBehavior,0'}
      - {kind: request, text: '{topic: SetInterruptBehavior, data: {robot_name: robot1, timeout: soon}}', valid: false, violation: invalid-argument-value}

  SetRobotPreset:
    section: '7.11'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "the vendor client sends it; ReleaseControl first when the axis count changes (seed 1)"}
      - {key: preset_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed, note: "presets are switched between moves during operation (3.4 stateful commands)"}
    requires: {value: [project_loaded], confidence: assumed,
      note: "documented: ReleaseControl first when the new preset changes the robot's axis count (RP305)"}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: SetRobotPreset, id: 31, data: {robot_name: robot1, preset_name: gripper_open}}', valid: true}
      - {kind: yaml_response, text: '{topic: SetRobotPreset, type: Response, id: 31}'}
      - {kind: yaml_response, text: '{topic: SetRobotPreset, type: Response, id: 31, error: {code: 3103, msg: PRESET_NOT_FOUND}}'}
      - {kind: csv_response, text: 'SetRobotPreset,0'}
      - {kind: request, text: "{topic: SetRobotPreset, data: {robot_name: robot1, preset_name: ''}}", valid: true, violation: null-like-string, note: "accepted by the formation rules (a warning, not a rejection)"}

  GetRobotPresets:
    section: '7.12'
    group: robot
    since: '2.2'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [active_preset, presets], csv_fields: [active_preset, 'presets*'], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetRobotPresets, id: 32, data: {robot_name: robot1}}', valid: true}
      - {kind: yaml_response, text: '{topic: GetRobotPresets, type: Response, id: 32, data: {active_preset: gripper_open, presets: [gripper_open, gripper_closed]}}'}
      - {kind: csv_response, text: 'GetRobotPresets,0,gripper_open,gripper_open,gripper_closed'}

  Move:
    section: '7.14'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "robot.yaml:move_early", note: "early-2.x key; 2.4 spelling unconfirmed (architecture adopts it)"}
      - {key: target, type: name, required: false, confidence: inferred, source: "robot.yaml:move_early", note: "goal: a target of the project or created by CreateTarget"}
      - {key: pose, type: pose, required: false, units: 'mm, deg', confidence: inferred, source: "robot.yaml:move_early",
         note: "[x, y, z, r, p, y]; r,p,y fixed-axis X-Y-Z, robot base frame unless ref_frame (architecture, assumed)"}
      - {key: config, type: floats, required: false, units: 'deg (revolute), mm (prismatic)', confidence: inferred, type_confidence: assumed,
         source: "seed:5 (matrix row 'config')", note: "full joint configuration incl. external axes (seed 5 footnote); key spelling from the matrix label"}
      - {key: move_type, type: enum, required: false, default: roadmap, allowed: [roadmap, direct, planning, '0', '1', '2'], confidence: documented, allowed_confidence: inferred, default_confidence: assumed,
         source: "robot.yaml:move_early (key); seed:5 (values); vc:control_ur.py (integers)",
         note: "the three names are documented (seed 5); a real 2022 cell sent move_type: 0 in CombinedMove segments and the controller ran it, so integers are accepted too (which integer means which move type is not known); that no other spelling exists is inferred"}
      - {key: speed, type: float, required: false, default: 1.0, range: [0.01, 1.0], units: fraction of max velocity, confidence: inferred, default_confidence: assumed,
         source: "robot.yaml:move_early", note: "scales max velocity only; planning moves are capped at 0.1 by the controller"}
      - {key: interp, type: enum, required: false, default: joint, allowed: [joint, linear], aliases: {j: joint, l: linear}, confidence: inferred, allowed_confidence: assumed, default_confidence: assumed,
         source: "robot.yaml:move_early (key); vc:control_ur.py (interp: j)", note: "a real cell sent 'j' (accepted); 'l' for linear by analogy (assumed)"}
      - {key: smoothing, type: float, required: false, default: 0.0, range: [0.0, null], confidence: inferred, type_confidence: inferred, range_confidence: assumed, default_confidence: assumed,
         source: "robot.yaml:move_early (key); vc:control_ur.py (smoothing: 0.0 and 10.0)", note: "blending with the next queued move; 0 = stop at the goal. A real cell sent 10.0 and it ran, so no upper bound is known"}
      - {key: collision_check, type: bool, required: false, default: true, confidence: inferred, type_confidence: inferred, default_confidence: assumed,
         source: "robot.yaml:move_early (key); vc:control_ur.py (true/false)"}
      - {key: collision_check_dsm, type: bool, required: false, default: true, confidence: inferred, type_confidence: inferred, default_confidence: assumed,
         source: "robot.yaml:move_early (key); vc:control_ur.py (true/false); seed:1 revision 2022/03/21", note: "collision checking against the dynamic scene model (frames/boxes/objects)"}
      - {key: timeout, type: float, required: false, units: s, confidence: inferred, type_confidence: assumed, source: "robot.yaml:move_early (key)",
         note: "planning timeout; omitted = controller default"}
      - {key: relative, type: bool, required: false, default: false, confidence: inferred, type_confidence: inferred, default_confidence: assumed,
         source: "robot.yaml:move_early (key); vc:control_ur.py (true/false)", note: "pose/config is an offset from the current state (incl. external axes since 2.3)"}
      - {key: ref_frame, type: name, required: false, confidence: inferred, source: "robot.yaml:move_early", note: "frame of pose; default robot base frame (assumed)"}
      - {key: preset_name, type: name, required: false, confidence: inferred, source: "robot.yaml:move_early; seed:1 revisions 2022/03/21, 2022/05/31",
         note: "switch to this preset for the move; omitted = active preset"}
      - {key: trigger, type: mapping, required: false, confidence: inferred, type_confidence: inferred, source: "robot.yaml:move_early",
         note: "since 2.2: set an output during the move",
         args: [
           {key: name, type: name, required: true, confidence: inferred, source: "robot.yaml:move_early"},
           {key: output, type: bool, required: false, default: true, confidence: inferred, type_confidence: assumed, default_confidence: assumed, source: "robot.yaml:move_early"},
           {key: time, type: float, required: false, default: 0.0, units: s, confidence: inferred, type_confidence: assumed, default_confidence: assumed,
            source: "robot.yaml:move_early", note: "seconds after move start (assumed)"}]}
      - {key: external_axes, type: any, required: false, confidence: inferred, type_confidence: assumed, source: "robot.yaml:move_early",
         note: "a mapping {<axis name>: active | <number>} whose keys are the project's axis names, so it is typed any; only with pose goals (seed 5)"}
      - {key: ext_axes, type: any, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py",
         note: "the 2.0 client's spelling; the 2.4 revision history says external_axes (both accepted here)"}
      - {key: costs, type: any, required: false, confidence: documented, type_confidence: assumed, source: "robot.yaml:doc24 revision 2023/03/27",
         note: "since 2.3; a mapping of cost weights whose names were not recovered, so typed any; their sum is unconstrained (2.6 note)"}
      - {key: shortest_path_only, type: bool, required: false, default: false, confidence: documented, type_confidence: assumed, default_confidence: assumed,
         source: "robot.yaml:doc24 revision 2023/06/12", note: "since 2.4"}
    one_of: {value: [[target, pose, config]], confidence: inferred, source: "seed:5; robot.yaml:move_goal_formats.placeholder_rule",
      note: "the structure's 'goal' is a placeholder for exactly one goal-type key"}
    unsupported_combinations:
      - {keys: [config], values: {move_type: planning}, confidence: documented, source: "seed:5", note: "config + planning: Not supported"}
      - {keys: [target, external_axes], values: {}, confidence: documented, source: "seed:5", note: "external_axes with a target: N/A"}
      - {keys: [config, external_axes], values: {}, confidence: documented, source: "seed:5", note: "external_axes with a config: N/A"}
    seq: {value: true, confidence: documented, source: "seed:3.3"}
    feedback: {value: false, confidence: assumed, note: "only CombinedMove sends Feedback (per segment)"}
    replies:
      Response: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed, source: architecture}
      DelayedResponse: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed, source: architecture, note: "CSV topic MoveResult"}
    modes: {value: [OPERATION], confidence: assumed, source: "robot.yaml:Move modes_guess"}
    requires: {value: [project_loaded, robot_connected, robot_control, robot_active], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: Move, id: 7, data: {robot_name: robot1, target: pick_1}}', valid: true}
      - {kind: request, text: '{topic: move, id: 8, data: {robot_name: robot1, pose: [600, 0, 400, 180, 0, 90], move_type: direct, interp: linear, speed: 0.5}}', valid: true}
      - {kind: request, text: '{topic: Move, id: 9, data: {robot_name: robot1, config: [0, -30, 60, 0, 45, 0], move_type: direct}}', valid: true}
      - {kind: request, text: '{topic: Move, id: 10, data: {robot_name: robot1, pose: [500, 100, 300, 180, 0, 0], move_type: planning, speed: 0.1, external_axes: {rail: active}, trigger: {name: glue_on, output: on, time: 0.5}}}', valid: true}
      - {kind: yaml_response, text: '{topic: Move, type: Response, id: 7, data: {seq: 12}}', source: architecture}
      - {kind: yaml_response, text: '{topic: Move, type: DelayedResponse, id: 7, data: {seq: 12}}'}
      - {kind: yaml_response, text: '{topic: Move, type: Response, id: 7, error: {code: 2001, msg: SERVER_NOT_IN_OPERATION_MODE}}'}
      - {kind: csv_response, text: 'Move,0,12', source: architecture}
      - {kind: csv_response, text: 'MoveResult,0,12', source: architecture}
      - {kind: csv_response, text: 'MoveResult,2002,12', note: "cancelled by CancelMove"}
      - {kind: request, text: '{topic: Move, data: {robot_name: robot1, config: [0, -30, 60, 0, 45, 0], move_type: planning}}', valid: false, violation: unsupported-move-combination}
      - {kind: request, text: '{topic: Move, data: {robot_name: robot1, target: pick_1, external_axes: {rail: 100}}}', valid: false, violation: unsupported-move-combination}
      - {kind: request, text: '{topic: Move, data: {robot_name: robot1, target: pick_1, speed: 1.5}}', valid: false, violation: argument-out-of-range}
      - {kind: request, text: '{topic: Move, data: {robot_name: robot1, target: pick_1, move_type: teleport}}', valid: false, violation: invalid-argument-value}
      - {kind: request, text: '{topic: Move, data: {robot_name: robot1, pose: [600, 0, 400]}}', valid: false, violation: invalid-argument-value}
      - {kind: request, text: '{topic: Move, data: {robot_name: robot1}}', valid: false, violation: missing-required-argument}
      - {kind: request, text: '{topic: Move, data: {robot_name: robot1, target: pick_1, sped: 0.2}}', valid: true, violation: unknown-argument, note: "accepted by the formation rules (a warning, not a rejection)"}
      - {kind: request, text: '{data: {collision_check: true, collision_check_dsm: true, interp: j, move_type: planning, pose: [0, 0, -19, 0, 0, 0], relative: true, robot_name: UR5, smoothing: 0.0, speed: 0.08}, topic: Move}', valid: true, source: "vc:control_ur.py (dialect and values)"}
    notes: "Early-2.x structure (robot.yaml:move_early): '{topic: Move,data: {robot_name: <value>,goal: <values>,speed: <value>,move_type: <value>,smoothing: <value>,interp: <value>,collision_check: <value>,collision_check_dsm: <value>,timeout: <value>,relative: <value>,ref_frame: <value>,preset_name: <value>, trigger: {name: <value>, output: <value>, time: <value>}, external_axes: {<axis name 1>: active, <axis name 2>: <value>}}}'. Moves sent while the robot moves are queued (7.13)."

  CombinedMove:
    section: '7.15'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "robot.yaml:move_early (Move's key); vc:PythonASCIICommander.py"}
      - {key: moves, type: segments, segment_of: Move, segment_optional: [robot_name], max_items: 10, required: true, confidence: inferred, max_items_confidence: inferred,
         source: "vc:PythonASCIICommander.py (key, up to 10 segments); vc:control_ur.py (segment values)",
         note: "each segment is a Move data mapping with its own robot_name and speed (vendor client), checked with Move's arguments, one_of and unsupported combinations (section 5 applies per segment); a segment without robot_name takes the CombinedMove's (assumed)"}
      - {key: preset_name, type: name, required: false, confidence: inferred, source: "seed:1 revision 2022/03/21", note: "preset for the whole CombinedMove; a segment's own preset_name overrides it"}
    seq: {value: true, confidence: documented, source: "seed:3.3 (a Feedback per segment before the CombinedMove's DelayedResponse)"}
    feedback: {value: true, confidence: documented, source: "seed:3.3", note: "one Feedback per completed segment, before the DelayedResponse"}
    replies:
      Response: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed, source: architecture}
      Feedback: {yaml_keys: [seq, segment], csv_fields: [segment, seq], confidence: assumed, note: "segment = 0-based index of the finished segment; CSV topic CombinedMoveFeedback (documented suffix)"}
      DelayedResponse: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed, note: "CSV topic CombinedMoveResult"}
    modes: {value: [OPERATION], confidence: assumed}
    requires: {value: [project_loaded, robot_connected, robot_control, robot_active], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: CombinedMove, id: 40, data: {robot_name: robot1, moves: [{target: pick_1}, {pose: [600, 0, 400, 180, 0, 90], move_type: direct, interp: linear}, {target: place_1, smoothing: 0.5}]}}', valid: true}
      - {kind: yaml_response, text: '{topic: CombinedMove, type: Response, id: 40, data: {seq: 13}}'}
      - {kind: yaml_response, text: '{topic: CombinedMove, type: Feedback, id: 40, data: {seq: 13, segment: 0}}'}
      - {kind: yaml_response, text: '{topic: CombinedMove, type: DelayedResponse, id: 40, data: {seq: 13}}'}
      - {kind: csv_response, text: 'CombinedMove,0,13'}
      - {kind: csv_response, text: 'CombinedMoveFeedback,0,0,13', note: "seq last (vendor client reads it from the last field)"}
      - {kind: csv_response, text: 'CombinedMoveResult,0,13'}
      - {kind: request, text: '{topic: CombinedMove, data: {robot_name: robot1}}', valid: false, violation: missing-required-argument}
      - {kind: request, text: '{data: {moves: [{interp: j, move_type: 0, pose: [127.775, -50.649, 201.619, 1.724, -179.921, -179.977], relative: false, robot_name: UR5, smoothing: 10.0, speed: 1.0}], robot_name: UR5}, topic: CombinedMove}', valid: true, source: "vc:control_ur.py (dialect and values)"}
    notes: "Segment list `moves` of up to 10 Move data mappings, each with its own robot_name and speed (vendor 2.0 client). 2.2 added external_axes and triggers (per segment, assumed)."

  CancelMove:
    section: '7.16'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: acceleration_factor, type: float, required: false, default: 0.8, range: [0.01, 1.0], confidence: documented, type_confidence: assumed,
         range_confidence: assumed, default_confidence: assumed, source: "robot.yaml:doc24 revision 2023/03/24",
         note: "since 2.3; 2.2 ramped down at a fixed 80%, kept as the default"}
    seq: {value: false, confidence: assumed, note: "immediate; the cancelled Move/CombinedMove ends with DelayedResponse code 2002"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [OPERATION], confidence: documented, source: "seed:1 revision 2022/05/12"}
    requires: {value: [project_loaded, robot_connected], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: CancelMove, id: 41, data: {robot_name: robot1}}', valid: true}
      - {kind: request, text: '{topic: CancelMove, id: 42, data: {robot_name: robot1, acceleration_factor: 0.5}}', valid: true}
      - {kind: yaml_response, text: '{topic: CancelMove, type: Response, id: 41}'}
      - {kind: csv_response, text: 'CancelMove,0'}
      - {kind: request, text: '{topic: CancelMove, data: {robot_name: robot1, acceleration_factor: 0}}', valid: false, violation: argument-out-of-range}
    notes: "Also drops the robot's queued Move/CombinedMove commands (2022/08/08 clarification, detail assumed)."

  GetTargets:
    section: '7.17'
    group: robot
    since: '2.4'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [targets], csv_fields: ['targets*'], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetTargets, id: 43, data: {robot_name: robot1}}', valid: true}
      - {kind: yaml_response, text: '{topic: GetTargets, type: Response, id: 43, data: {targets: [pick_1, place_1]}}'}
      - {kind: csv_response, text: 'GetTargets,0,pick_1,place_1'}

  CreateTarget:
    section: '7.18'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: target_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "taken from the robot's current joints / TCP unless a pose or joint_config is given"}
      - {key: pose, type: pose, required: false, units: 'mm, deg', confidence: assumed, note: "spelling as UpdateTarget's documented pose key"}
      - {key: joint_config, type: floats, required: false, confidence: assumed, note: "spelling as UpdateTarget's documented joint_config key"}
      - {key: ref_frame, type: name, required: false, confidence: assumed}
      - {key: preset_name, type: name, required: false, confidence: assumed, note: "omitted = the robot's active preset"}
      - {key: autoconnect, type: bool, required: false, default: true, confidence: assumed,
         note: "since 2.2 a target can be created without connections (revision 2022/12/03); the key is ours"}
    one_of: {value: [[pose, joint_config]], confidence: assumed}
    seq: {value: true, confidence: inferred, source: "seed:1 revision 2022/05/12 (CreateTargetResult)"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed}
      DelayedResponse: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed, note: "CSV topic CreateTargetResult is documented"}
    modes: {value: [CONFIG], confidence: inferred, source: "vc:PythonASCIICommander.py", note: "roadmap editing: only in CONFIG mode"}
    requires: {value: [project_loaded, robot_connected], confidence: inferred, source: "vc:PythonASCIICommander.py",
      note: "the robot must be connected: without a pose or joint_config the target is taken from its current joints / TCP"}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: CreateTarget, id: 44, data: {robot_name: robot1, target_name: pick_2, pose: [650, -100, 300, 180, 0, 90]}}', valid: true}
      - {kind: request, text: '{topic: CreateTarget, id: 45, data: {robot_name: robot1, target_name: park, joint_config: [0, 0, 0, 0, 90, 0], autoconnect: no}}', valid: true}
      - {kind: yaml_response, text: '{topic: CreateTarget, type: Response, id: 44, data: {seq: 14}}'}
      - {kind: yaml_response, text: '{topic: CreateTarget, type: DelayedResponse, id: 44, data: {seq: 14}}'}
      - {kind: csv_response, text: 'CreateTarget,0,14'}
      - {kind: csv_response, text: 'CreateTargetResult,0,14', source: "seed:1 revision 2022/05/12 (topic name)"}
      - {kind: request, text: '{topic: CreateTarget, data: {robot_name: robot1, target_name: pick.2, pose: [650, -100, 300, 180, 0, 90]}}', valid: false, violation: invalid-string-characters}

  UpdateTarget:
    section: '7.19'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: target_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "taken from the robot's current joints / TCP unless a pose or joint_config is given"}
      - {key: pose, type: pose, required: false, units: 'mm, deg', confidence: documented, type_confidence: inferred, source: "robot.yaml:doc24 revision 2023/03/24"}
      - {key: joint_config, type: floats, required: false, confidence: documented, type_confidence: assumed, source: "robot.yaml:doc24 revision 2023/06/12"}
      - {key: ref_frame, type: name, required: false, confidence: documented, type_confidence: inferred, source: "robot.yaml:doc24 revision 2023/06/12"}
      - {key: object_states, type: any, required: false, confidence: documented, type_confidence: assumed, source: "robot.yaml:doc24 revision 2023/03/24",
         note: "object states the target is valid for; shape unknown (a mapping object -> state, assumed)"}
      - {key: regenerate_autoconnects, type: bool, required: false, default: false, confidence: inferred, type_confidence: assumed, default_confidence: assumed,
         source: "seed:1 revision 2022/04/08", note: "the optional regeneration exists; the key is ours"}
    seq: {value: true, confidence: inferred, source: "vc:PythonASCIICommander.py (expects a DelayedResponse)"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed}
      DelayedResponse: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed}
    modes: {value: [CONFIG], confidence: inferred, source: "vc:PythonASCIICommander.py", note: "roadmap editing: only in CONFIG mode"}
    requires: {value: [project_loaded, robot_connected], confidence: inferred, source: "vc:PythonASCIICommander.py",
      note: "the robot must be connected: without a pose or joint_config the target is taken from its current joints / TCP"}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: UpdateTarget, id: 46, data: {robot_name: robot1, target_name: pick_2, pose: [650, -120, 300, 180, 0, 90], ref_frame: table}}', valid: true}
      - {kind: yaml_response, text: '{topic: UpdateTarget, type: Response, id: 46, data: {seq: 15}}'}
      - {kind: csv_response, text: 'UpdateTarget,0,15'}
      - {kind: csv_response, text: 'UpdateTargetResult,0,15'}
    notes: "Auto-connect constraints are kept at the new location (documented 2022/05/12). Sending both pose and joint_config is ambiguous (not enforced)."

  RenameTarget:
    section: '7.20'
    group: robot
    since: '2.2'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed}
      - {key: target_name, type: name, required: true, confidence: assumed}
      - {key: new_name, type: name, required: true, confidence: assumed}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: RenameTarget, id: 47, data: {robot_name: robot1, target_name: pick_2, new_name: pick_b}}', valid: true}
      - {kind: yaml_response, text: '{topic: RenameTarget, type: Response, id: 47}'}
      - {kind: csv_response, text: 'RenameTarget,0'}

  RemoveTarget:
    section: '7.21'
    group: robot
    since: '2.2'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed}
      - {key: target_name, type: name, required: true, confidence: assumed}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: RemoveTarget, id: 48, data: {robot_name: robot1, target_name: pick_b}}', valid: true}
      - {kind: yaml_response, text: '{topic: RemoveTarget, type: Response, id: 48, error: {code: 3102, msg: TARGET_NOT_FOUND}}'}
      - {kind: csv_response, text: 'RemoveTarget,0'}

  AddConnection:
    section: '7.22'
    group: robot
    since: '2.2'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed}
      - {key: from_target, type: name, required: true, confidence: assumed}
      - {key: to_target, type: name, required: true, confidence: assumed}
      - {key: connection_type, type: enum, required: false, default: joint, allowed: [joint, cartesian], confidence: assumed,
         source: "robot.yaml:create_roadmap", note: "RapidPlan Create connections are Joint or Cartesian; whether the API exposes it is unknown"}
    seq: {value: true, confidence: assumed, note: "the edge is collision-checked/planned, which takes time (like CreateTarget)"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed}
      DelayedResponse: {yaml_keys: [seq], csv_fields: [seq], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: AddConnection, id: 49, data: {robot_name: robot1, from_target: pick_1, to_target: place_1}}', valid: true}
      - {kind: yaml_response, text: '{topic: AddConnection, type: Response, id: 49, data: {seq: 16}}'}
      - {kind: csv_response, text: 'AddConnection,0,16'}
      - {kind: csv_response, text: 'AddConnectionResult,0,16'}
      - {kind: request, text: '{topic: AddConnection, data: {robot_name: robot1, from_target: pick_1, to_target: place_1, connection_type: curved}}', valid: false, violation: invalid-argument-value}

  RemoveConnection:
    section: '7.23'
    group: robot
    since: '2.2'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: assumed}
      - {key: from_target, type: name, required: true, confidence: assumed}
      - {key: to_target, type: name, required: true, confidence: assumed}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: true, confidence: documented, source: "seed:3.5"}
    examples:
      - {kind: request, text: '{topic: RemoveConnection, id: 50, data: {robot_name: robot1, from_target: pick_1, to_target: place_1}}', valid: true}
      - {kind: yaml_response, text: '{topic: RemoveConnection, type: Response, id: 50}'}
      - {kind: csv_response, text: 'RemoveConnection,0'}

  GetJointConfiguration:
    section: '7.24'
    group: robot
    since: '2.2'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: native, type: bool, required: false, default: false, confidence: documented, type_confidence: assumed, default_confidence: assumed,
         source: "robot.yaml:doc24 revision 2023/03/24", note: "since 2.3; true: values in the robot controller's native convention/units (assumed meaning)"}
      - {key: with_joint_names, type: bool, required: false, default: false, confidence: documented, type_confidence: assumed, default_confidence: assumed,
         source: "robot.yaml:doc24 revision 2023/06/12", note: "since 2.4; true adds data.joint_names in YAML (CSV unchanged, assumed)"}
    seq: {value: false, confidence: inferred, source: "robot.yaml:GetJointConfiguration seq_note"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [joints], csv_fields: ['joints*'], confidence: assumed,
        note: "seed 3.3 cites this command as the example of a YAML list broken out into CSV fields (documented); key name joints is ours"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [project_loaded, robot_connected], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetJointConfiguration, id: 51, data: {robot_name: robot1}}', valid: true}
      - {kind: request, text: '{topic: GetJointConfiguration, id: 52, data: {robot_name: robot1, with_joint_names: yes}}', valid: true}
      - {kind: yaml_response, text: '{topic: GetJointConfiguration, type: Response, id: 51, data: {joints: [0.0, -30.0, 60.0, 0.0, 45.0, 0.0]}}'}
      - {kind: csv_response, text: 'GetJointConfiguration,0,0.0,-30.0,60.0,0.0,45.0,0.0'}
      - {kind: request, text: '{topic: GetJointConfiguration, data: {robot_name: robot1, native: perhaps}}', valid: false, violation: invalid-boolean}

  GetTCPPose:
    section: '7.25'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: ref_frame, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "as Move's ref_frame; default robot base frame"}
    seq: {value: false, confidence: inferred}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [pose], csv_fields: ['pose*'], confidence: assumed,
        note: "YAML key pose is documented (revision 2022/05/12: 'pose, not tcp_pose'); CSV layout (6 fields x,y,z,r,p,y) assumed"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [project_loaded, robot_connected], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetTCPPose, id: 53, data: {robot_name: robot1}}', valid: true}
      - {kind: yaml_response, text: '{topic: GetTCPPose, type: Response, id: 53, data: {pose: [600.0, 0.0, 400.0, 180.0, 0.0, 90.0]}}'}
      - {kind: csv_response, text: 'GetTCPPose,0,600.0,0.0,400.0,180.0,0.0,90.0'}

  GetJointAngles:
    section: '7.24'
    group: robot
    since: '2.0'
    deprecated: {value: true, confidence: documented, source: "seed:1 revisions 2022/05/31, 2022/12/05"}
    replaced_by: GetJointConfiguration
    args:
      - {key: robot_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    seq: {value: false, confidence: inferred}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [joints], csv_fields: ['joints*'], confidence: assumed, note: "answered like GetJointConfiguration"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [project_loaded, robot_connected], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetJointAngles, id: 54, data: {robot_name: robot1}}', valid: true, violation: deprecated-topic, note: "accepted by the formation rules (a warning, not a rejection)"}
      - {kind: yaml_response, text: '{topic: GetJointAngles, type: Response, id: 54, data: {joints: [0.0, -30.0, 60.0, 0.0, 45.0, 0.0]}}'}
      - {kind: csv_response, text: 'GetJointAngles,0,0.0,-30.0,60.0,0.0,45.0,0.0'}
    notes: "Deprecated in 2.2, replaced by GetJointConfiguration. Still accepted in 2.4 (assumed: 'both are supported' in 2022/05/31, no removal note). No native/with_joint_names (added after the deprecation)."

  # ---------------------------------------------------------------- 8 Scene Modeling
  GetObjectStates:
    section: '8.1'
    group: scene
    since: '2.3'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [object_states], csv_fields: ['object_states*'], confidence: assumed,
        note: "YAML: a mapping object_name -> state_name; CSV: alternating object,state fields"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetObjectStates, id: 60}', valid: true}
      - {kind: yaml_response, text: '{topic: GetObjectStates, type: Response, id: 60, data: {object_states: {fixture_1: clamped, door: open}}}'}
      - {kind: csv_response, text: 'GetObjectStates,0,fixture_1,clamped,door,open'}

  GetStatefulObjects:
    section: '8.2'
    group: scene
    since: '2.4'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [objects], csv_fields: ['objects*'], confidence: assumed, note: "names of the project's stateful objects (Profinet limit 32)"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetStatefulObjects, id: 61}', valid: true}
      - {kind: yaml_response, text: '{topic: GetStatefulObjects, type: Response, id: 61, data: {objects: [fixture_1, door]}}'}
      - {kind: csv_response, text: 'GetStatefulObjects,0,fixture_1,door'}

  SetObjectState:
    section: '8.3'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: object_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
      - {key: state_name, type: name, required: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed, note: "object states (fixtures, doors) change during production"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: true, confidence: documented, source: "seed:3.5; seed:1 revision 2022/04/08"}
    examples:
      - {kind: request, text: '{topic: SetObjectState, id: 62, data: {object_name: fixture_1, state_name: clamped}}', valid: true}
      - {kind: yaml_response, text: '{topic: SetObjectState, type: Response, id: 62}'}
      - {kind: yaml_response, text: '{topic: SetObjectState, type: Response, id: 62, error: {code: 3107, msg: OBJECT_STATE_NOT_FOUND}}'}
      - {kind: csv_response, text: 'SetObjectState,0'}
      - {kind: request, text: '{topic: SetObjectState, data: {object_name: fixture_1, state_name: ~}}', valid: true, violation: null-like-string, note: "accepted by the formation rules (a warning, not a rejection)"}

  GetFrames:
    section: '8.4'
    group: scene
    since: '2.3'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args: []
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [frames], csv_fields: ['frames*'], confidence: assumed, note: "frame names (project and AddFrame)"}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "read-only query"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: inferred}
    examples:
      - {kind: request, text: '{topic: GetFrames, id: 63}', valid: true}
      - {kind: yaml_response, text: '{topic: GetFrames, type: Response, id: 63, data: {frames: [world, table]}}'}
      - {kind: csv_response, text: 'GetFrames,0,world,table'}

  AddFrame:
    section: '8.5'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: frame_name, type: name, required: true, confidence: assumed}
      - {key: pose, type: pose, required: false, default: [0, 0, 0, 0, 0, 0], units: 'mm, deg', confidence: assumed, note: "placement in the parent frame; the vendor client sends offset instead"}
      - {key: parent_frame, type: name, required: false, default: world, confidence: assumed}
      - {key: offset, type: any, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed, note: "dynamic scene modeling (DSM) is meant for run time"}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:1 revision 2022/04/14; seed:3.5"}
    examples:
      - {kind: request, text: '{topic: AddFrame, id: 64, data: {frame_name: pallet_1, pose: [1200, 300, 0, 0, 0, 45]}}', valid: true}
      - {kind: yaml_response, text: '{topic: AddFrame, type: Response, id: 64}'}
      - {kind: csv_response, text: 'AddFrame,0'}
      - {kind: request, text: '{topic: AddFrame, data: {frame_name: pallet_1, pose: [1200, 300, 0, 0, 0, x]}}', valid: false, violation: invalid-argument-value}

  UpdateFrame:
    section: '8.6'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: frame_name, type: name, required: true, confidence: assumed}
      - {key: pose, type: pose, required: false, units: 'mm, deg', confidence: inferred, source: "vc:PythonASCIICommander.py (pose?)"}
      - {key: parent_frame, type: name, required: false, confidence: assumed, note: "omitted = keep the current parent"}
      - {key: reference_frame, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "the frame the pose or offset is given in; UpdateFrame cannot re-parent"}
      - {key: offset, type: any, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5 (Scene Modeling commands)"}
    examples:
      - {kind: request, text: '{topic: UpdateFrame, id: 65, data: {frame_name: pallet_1, pose: [1210, 300, 0, 0, 0, 44.5]}}', valid: true}
      - {kind: yaml_response, text: '{topic: UpdateFrame, type: Response, id: 65}'}
      - {kind: csv_response, text: 'UpdateFrame,0'}

  RemoveFrames:
    section: '8.7'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: frame_names, type: names, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "omitted: removes all"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5 (Scene Modeling commands)"}
    examples:
      - {kind: request, text: '{topic: RemoveFrames, id: 66, data: {frame_names: [pallet_1]}}', valid: true}
      - {kind: yaml_response, text: '{topic: RemoveFrames, type: Response, id: 66}'}
      - {kind: csv_response, text: 'RemoveFrames,0'}

  AddBox:
    section: '8.8'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: box_name, type: name, required: true, confidence: assumed}
      - {key: size, type: floats, length: 3, required: false, units: mm, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "[x, y, z] edge lengths (the vendor client's key)"}
      - {key: dimensions, type: floats, length: 3, required: false, units: mm, confidence: assumed, note: "our earlier spelling of size, still accepted"}
      - {key: pose, type: pose, required: false, default: [0, 0, 0, 0, 0, 0], units: 'mm, deg', confidence: assumed, note: "placement of the box origin in parent_frame"}
      - {key: origin, type: enum, required: false, default: center, allowed: [center, corner], confidence: assumed,
         source: "seed:1 revision 2022/04/14", note: "a box-origin argument exists (documented); its key and values are ours"}
      - {key: offset, type: floats, length: 3, required: false, default: [0, 0, 0], units: mm, confidence: assumed,
         source: "seed:1 revision 2022/04/14", note: "an offset argument exists (documented); key and shape are ours"}
      - {key: parent_frame, type: name, required: false, default: world, confidence: assumed}
    one_of: {value: [[size, dimensions]], confidence: assumed, note: "the box's edge lengths are needed under one of the two spellings"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5 (Scene Modeling commands)"}
    examples:
      - {kind: request, text: '{topic: AddBox, id: 67, data: {box_name: carton_1, dimensions: [400, 300, 250], pose: [1200, 300, 125, 0, 0, 0], parent_frame: world}}', valid: true}
      - {kind: yaml_response, text: '{topic: AddBox, type: Response, id: 67}'}
      - {kind: csv_response, text: 'AddBox,0'}
      - {kind: request, text: '{topic: AddBox, data: {box_name: carton_1, dimensions: [400, 300]}}', valid: false, violation: invalid-argument-value}

  AddObject:
    section: '8.9'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: object_name, type: name, required: true, confidence: assumed, note: "name of the new scene object"}
      - {key: object_type, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "a geometry defined in the project (the vendor client's key)"}
      - {key: model_name, type: name, required: false, confidence: assumed, note: "our earlier spelling of object_type, still accepted"}
      - {key: pose, type: pose, required: false, default: [0, 0, 0, 0, 0, 0], units: 'mm, deg', confidence: assumed}
      - {key: parent_frame, type: name, required: false, default: world, confidence: assumed}
      - {key: offset, type: any, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    one_of: {value: [[object_type, model_name]], confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5 (Scene Modeling commands)"}
    examples:
      - {kind: request, text: '{topic: AddObject, id: 68, data: {object_name: part_7, model_name: bracket, pose: [800, 0, 50, 0, 0, 0]}}', valid: true}
      - {kind: yaml_response, text: '{topic: AddObject, type: Response, id: 68}'}
      - {kind: csv_response, text: 'AddObject,0'}

  RemoveBoxes:
    section: '8.10'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: box_names, type: names, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "omitted: removes all"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5 (Scene Modeling commands)"}
    examples:
      - {kind: request, text: '{topic: RemoveBoxes, id: 69, data: {box_names: [carton_1]}}', valid: true}
      - {kind: yaml_response, text: '{topic: RemoveBoxes, type: Response, id: 69}'}
      - {kind: csv_response, text: 'RemoveBoxes,0'}

  RemoveObjects:
    section: '8.11'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: object_names, type: names, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "omitted: removes all"}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5 (Scene Modeling commands)"}
    examples:
      - {kind: request, text: '{topic: RemoveObjects, id: 70, data: {object_names: [part_7]}}', valid: true}
      - {kind: yaml_response, text: '{topic: RemoveObjects, type: Response, id: 70}'}
      - {kind: csv_response, text: 'RemoveObjects,0'}

  Reparent:
    section: '8.12'
    group: scene
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: box_name, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "the box to carry (the vendor client's key)"}
      - {key: child_name, type: name, required: false, confidence: assumed, note: "our earlier spelling (a frame, box or object), still accepted"}
      - {key: parent_frame, type: name, required: false, confidence: inferred, source: "vc:PythonASCIICommander.py", note: "a robot's default TCP frame is <robot_name>_default_tcp"}
      - {key: parent_name, type: name, required: false, confidence: assumed, note: "our earlier spelling of parent_frame, still accepted"}
      - {key: keep_world_pose, type: bool, required: false, default: true, confidence: assumed}
    one_of: {value: [[box_name, child_name], [parent_frame, parent_name]], confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed}
    persisted: {value: false, confidence: documented, source: "seed:3.5 (Scene Modeling commands)"}
    examples:
      - {kind: request, text: '{topic: Reparent, id: 71, data: {child_name: carton_1, parent_name: pallet_1}}', valid: true}
      - {kind: yaml_response, text: '{topic: Reparent, type: Response, id: 71}'}
      - {kind: csv_response, text: 'Reparent,0'}

  # ---------------------------------------------------------------- 9 Robot + Scene Modeling
  SetWorkcellState:
    section: '9.1'
    group: robot_scene
    since: '2.4'
    deprecated: {value: false, confidence: documented}
    replaced_by: null
    args:
      - {key: presets, type: any, required: false, confidence: assumed, note: "a mapping robot_name -> preset_name"}
      - {key: object_states, type: any, required: false, confidence: assumed, note: "a mapping object_name -> state_name"}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION], confidence: assumed}
    requires: {value: [project_loaded], confidence: assumed, note: "all-or-nothing: on any unknown name nothing changes (S12 2.9 secondary: strict validation rolls back)"}
    persisted: {value: true, confidence: assumed, note: "sets presets and object states, both stored on disk (seed 3.5); the command itself is in neither list"}
    examples:
      - {kind: request, text: '{topic: SetWorkcellState, id: 80, data: {presets: {robot1: gripper_open, robot2: default}, object_states: {fixture_1: clamped}}}', valid: true}
      - {kind: yaml_response, text: '{topic: SetWorkcellState, type: Response, id: 80}'}
      - {kind: csv_response, text: 'SetWorkcellState,0'}
    notes: "New in 2.4 (revision 2023/06/12): robot presets and object states in one request (meaning from the section title)."

  # ---------------------------------------------------------------- named by the revision history only
  # The seed's revisions add these (2022/08/30) but the 2.4 contents list none of them and no argument or reply
  # was recovered: known topics (no RP105), with an argument list we do not know (no RP115).
  OverrideInspectError:
    section: '1 (revision 2022/08/30)'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    args: []
    args_complete: {value: false, confidence: documented, source: "seed:1 revision 2022/08/30", note: "description added; arguments not recovered"}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "not known; accepted in every mode so no mode finding rests on a guess"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: OverrideInspectError, id: 90}', valid: true}

  ToggleMonitorFaults:
    section: '1 (revision 2022/08/30)'
    group: project
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    args: []
    args_complete: {value: false, confidence: documented, source: "seed:1 revision 2022/08/30", note: "description added; arguments not recovered"}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "not known"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: ToggleMonitorFaults, id: 91}', valid: true}

  Calibrate:
    section: '1 (revision 2022/08/30)'
    group: robot
    since: '2.0'
    deprecated: {value: false, confidence: documented}
    args: []
    args_complete: {value: false, confidence: documented, source: "seed:1 revision 2022/08/30", note: "description added; arguments not recovered"}
    seq: {value: false, confidence: assumed}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed, note: "not known (seed 6.4 names a Calibration mode)"}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    examples:
      - {kind: request, text: '{topic: Calibrate, id: 92}', valid: true}

  # ---------------------------------------------------------------- 2.0 topics (vendor 2.0 client), not in 2.4
  ChoreographyInstall:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ChoreographyLoad:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ChoreographyStage:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ChoreographyRun:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ChoreographyStep:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: true, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ChoreographyCancel:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ChoreographyUnload:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ChoreographyUnstage:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ChoreographyUninstall:
    section: '2.0'
    group: robot
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (choreography); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ClearDSM:
    section: '2.0'
    group: scene
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (dynamic scene model); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."

  ReleaseBox:
    section: '2.0'
    group: scene
    only_in: '2.0'
    since: '2.0'
    deprecated: {value: false, confidence: inferred}
    args: []
    args_complete: {value: false, confidence: assumed}
    seq: {value: false, confidence: inferred, source: "vc:PythonASCIICommander.py"}
    feedback: {value: false, confidence: assumed}
    replies:
      Response: {yaml_keys: [], csv_fields: [], confidence: assumed}
    modes: {value: [CONFIG, OPERATION, FAULT, CALIBRATION], confidence: assumed}
    requires: {value: [], confidence: assumed}
    persisted: {value: false, confidence: assumed}
    notes: "A 2.0 topic of the vendor's 2.0 client (dynamic scene model); not in the 2.4 contents, so RP105 names it as 2.0-only (inferred: a 2.4 controller that still answers it shows up in spec-diff)."
