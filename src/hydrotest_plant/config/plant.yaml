# Parameters of the plant node (hydrotest_plant plant); descriptions and ranges
# are declared in hydrotest_plant/plant_node.py (PARAMS).
hydrotest_plant:
  ros__parameters:
    rig: nominal_l8              # or a rig file path
    dt: 1.0e-4                   # s, control period (10 kHz)
    substeps: 0                  # 0: from the stiffest pole (hydrotest_model.integration)
    time_mode: lockstep          # lockstep | wall
    wall_rate_hz: 1000.0         # Hz, wall mode across processes
    expected_subscribers: 1      # barrier: table_state readers (controller, + recorder, ...)
    wait_for_controller: true    # barrier: a controller ready on /hydrotest/controller_ready
    command_timeout_s: 0.1       # s, wall-mode watchdog (settable: ros2 param set)
    lockstep_command_timeout_s: 5.0  # s, no command for the current step: stop, re-send
    clock_period_steps: 10       # /clock at 1 kHz of simulated time
    auto_arm: false               # true: armed once the graph is up; false: call /hydrotest/arm
    valve_bandwidth_hz: 0.0      # Hz, 0: rig file
    dry_friction: -1.0           # N, < 0: rig file
    frame_id: R
    wakeup_latency_us: 0         # us, PM QoS request while running (0: idle CPUs poll; -1: none)
    # Supervisor limits (hydrotest_plant.supervisor): threshold in the unit shown and the
    # action when it is crossed: off | warn | hold (freeze the test, ramp to rest) | stop
    # (valves at null until re-armed). The command-staleness threshold is command_timeout_s.
    # Settable at run time (ros2 param set): in lockstep from the next run on.
    limits:
      stroke_margin: 0.01                # m, remaining stroke to an end stop (trips below)
      stroke_margin_action: stop
      translation: 0.08                  # m, |x, y, z| from home
      translation_action: hold
      rotation: 0.1                      # rad, |phi, theta, psi|
      rotation_action: hold
      velocity: 0.6                      # m/s
      velocity_action: hold
      angular_velocity: 0.6              # rad/s
      angular_velocity_action: hold
      acceleration: 50.0                 # m/s^2
      acceleration_action: warn
      angular_acceleration: 50.0         # rad/s^2
      angular_acceleration_action: warn
      pressure_min: 5.0e+5               # Pa, chamber pressure floor (cavitation; trips below)
      pressure_min_action: stop
      pressure_max: 2.2e+7               # Pa, chamber over-pressure
      pressure_max_action: stop
      tracking_error: 0.01               # m, against the reference
      tracking_error_action: hold
      angular_tracking_error: 0.02       # rad
      angular_tracking_error_action: hold
      saturation_time: 0.05              # s of uninterrupted valve saturation
      saturation_time_action: hold
      command_staleness_action: stop
