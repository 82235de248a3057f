# rapidplan-analyzer demo cell: one six-axis arm (robot1) at a table with a fixture, a wall behind it.
# Format: docs/cell-format.md. Units are fixed and stated here so nobody has to guess.
format: rapidplan-analyzer/cell 1
units: {length: mm, angle: deg}

robots:
  robot1:
    urdf: arm6.urdf
    capsules: true                    # check URDF cylinders as capsules (rounded ends), see docs
    base: [0, 0, 0, 0, 0, 0]          # robot base in the cell frame: x y z mm, r p y deg
    flange: flange                    # URDF frame the tool is mounted on
    tcp: [0, 0, 180, 0, 0, 0]         # flange -> TCP: gripper fingertip centre, 180 mm out
    joints: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]   # order the API reports them
    limits:                           # overrides of the URDF limits, deg
      joint_6: [-360, 360]
    velocity: urdf                    # deg/s from the URDF <limit velocity>
    targets:                          # joint values, deg, in the order of `joints` (as RapidPlan Create exports)
      home:           [0, -20, 0, 0, 110, 0]
      pick_approach:  [-24.23, 30.57, -40.72, 0, 100.15, -24.23]
      pick:           [-24.23, 30.14, -22.79, 0, 82.64, -24.23]
      place_approach: [24.23, 30.57, -40.72, 0, 100.15, 24.23]
      place:          [24.23, 30.14, -22.79, 0, 82.64, 24.23]
      # Deliberately bad: free at both ends, but a DIRECT joint move home -> fixture_clip swings the gripper
      # through the fixture (the demo session uses it to produce an RP402 collision finding).
      fixture_clip:   [0, 24.53, -21.83, 0, 87.3, 0]

obstacles:
  table:   {shape: box, size: [800, 1400, 700], pose: [1000, 0, 350, 0, 0, 0]}
  fixture: {shape: box, size: [160, 160, 300], pose: [850, 0, 850, 0, 0, 0]}
  wall:    {shape: box, size: [50, 3000, 2200], pose: [-750, 0, 1100, 0, 0, 0]}

safety:
  clearance_margin: 10        # mm
  joint_tolerance: 0.1        # deg
  tcp_tolerance: 1.0          # mm
  tcp_angle_tolerance: 0.5    # deg
  joint_resolution: 1.0       # deg per sample
  linear_resolution: 5.0      # mm per sample
