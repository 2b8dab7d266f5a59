# Parameters of the plant node (hydrotest_plant plant); descriptions and ranges
# are declared in hydrotest_plant/plant_node.py (PARAMS).
hydrotest_plant:
  ros__parameters:
    rig: nominal_l8              # or a rig file path
    dt: 1.0e-4                   # s, control period (10 kHz)
    substeps: 0                  # 0: from the stiffest pole (hydrotest_model.integration)
    time_mode: lockstep          # lockstep | wall
    wall_rate_hz: 1000.0         # Hz, wall mode across processes
    command_timeout_s: 0.01      # s, wall-mode watchdog
    expected_subscribers: 1      # lockstep barrier: controller (+ recorder, + setpoints)
    clock_period_steps: 10       # /clock at 1 kHz of simulated time
    auto_arm: true
    valve_bandwidth_hz: 0.0      # Hz, 0: rig file
    dry_friction: -1.0           # N, < 0: rig file
    frame_id: R
