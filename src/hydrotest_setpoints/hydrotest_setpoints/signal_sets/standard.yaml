# hydrotest signal set "standard": the industry transients of the paper's
# Figures 2a and 4a (Table 2 rows 1, 3, 5; every row of Table 3).
#
# Tapered sine bursts at qualification-like levels, 1 to 1.5 g at 10 to 25 Hz
# (DESIGN.md section 7): a few mm of displacement, at most about 0.13 m/s, far
# inside the valves' flow (no-load limit about 0.8 m/s per actuator with the
# nominal +/-2 mm spool) and below the frequencies where the unmodelled valve
# lag dominates (4 degrees at 50 Hz with the 1000 Hz valve). Six full-level
# cycles between two-cycle Hann tapers (NASA practice: 5 to 10 cycles).
#
# The default signal excites the three translations, staggered, and leaves the
# rotations at rest: their response is the coupling the grading measures (the
# payload's CG 0.5 m above P turns translational inertia into pitch and roll
# torques). rotation_bursts does the converse; six_dof_bursts excites all six
# DOFs (tracking only). Units: see hydrotest_setpoints.signal_set.
format_version: 1
name: standard
description: >-
  Industry transients: staggered tapered sine bursts of 1 to 1.5 g at 12 to
  22 Hz per DOF (paper Figures 2a, 4a), a few mm and at most 0.13 m/s.
amplitude_scale: 1.0
default: xyz_bursts

# Stated envelope of the set (checked by the tests): rotations in the same
# terms as translations at a 1.5 m lever arm (the table's half-width).
envelope:
  translation: {displacement_mm: 5.0, velocity_m_s: 0.2, acceleration_g: 1.6}
  rotation: {displacement_deg: 0.1, velocity_deg_s: 5.0, acceleration_rad_s2: 10.0}

signals:
  - name: xyz_bursts
    description: >-
      x 1.0 g at 12 Hz, y 1.0 g at 16 Hz, z 1.5 g at 20 Hz, each starting
      0.25 s after the previous one (overlapping): a multi-DOF transient.
    components:
      - {dof: x, type: sine_burst, frequency_hz: 12.0, cycles: 6, taper_cycles: 2,
         amplitude_g: 1.0, delay: 0.1}
      - {dof: y, type: sine_burst, frequency_hz: 16.0, cycles: 6, taper_cycles: 2,
         amplitude_g: 1.0, delay: 0.35}
      - {dof: z, type: sine_burst, frequency_hz: 20.0, cycles: 6, taper_cycles: 2,
         amplitude_g: 1.5, delay: 0.6}

  - name: heave_burst
    description: >-
      z 1.5 g at 20 Hz alone: the heave case of DESIGN.md section 6 (Case II
      RMS error 1.5 % with the 1000 Hz valve, triple pole at 2 pi 20 rad/s).
    components:
      - {dof: z, type: sine_burst, frequency_hz: 20.0, cycles: 6, taper_cycles: 2,
         amplitude_g: 1.5, delay: 0.1}

  - name: rotation_bursts
    description: >-
      Small roll, pitch and yaw bursts of 5 rad/s^2 (0.76 g at the 1.5 m lever
      arm) at 14, 18 and 22 Hz, staggered; the translations are the witnesses.
    components:
      - {dof: phi, type: sine_burst, frequency_hz: 14.0, cycles: 6, taper_cycles: 2,
         amplitude_rad_s2: 5.0, delay: 0.1}
      - {dof: theta, type: sine_burst, frequency_hz: 18.0, cycles: 6, taper_cycles: 2,
         amplitude_rad_s2: 5.0, delay: 0.35}
      - {dof: psi, type: sine_burst, frequency_hz: 22.0, cycles: 6, taper_cycles: 2,
         amplitude_rad_s2: 5.0, delay: 0.6}

  - name: six_dof_bursts
    description: >-
      xyz_bursts and rotation_bursts together: every DOF moves (grades tracking
      only, nothing is left to witness coupling).
    components:
      - {dof: x, type: sine_burst, frequency_hz: 12.0, cycles: 6, taper_cycles: 2,
         amplitude_g: 1.0, delay: 0.1}
      - {dof: y, type: sine_burst, frequency_hz: 16.0, cycles: 6, taper_cycles: 2,
         amplitude_g: 1.0, delay: 0.35}
      - {dof: z, type: sine_burst, frequency_hz: 20.0, cycles: 6, taper_cycles: 2,
         amplitude_g: 1.5, delay: 0.6}
      - {dof: phi, type: sine_burst, frequency_hz: 14.0, cycles: 6, taper_cycles: 2,
         amplitude_rad_s2: 5.0, delay: 0.1}
      - {dof: theta, type: sine_burst, frequency_hz: 18.0, cycles: 6, taper_cycles: 2,
         amplitude_rad_s2: 5.0, delay: 0.35}
      - {dof: psi, type: sine_burst, frequency_hz: 22.0, cycles: 6, taper_cycles: 2,
         amplitude_rad_s2: 5.0, delay: 0.6}

  - name: heave_shock
    description: >-
      1 g, 20 ms haversine shock in z with haversine pre- and post-pulses five
      times as long: rest to rest at zero displacement and velocity.
    components:
      - {dof: z, type: shock, shape: haversine, pulse_duration_ms: 20.0, amplitude_g: 1.0,
         compensation_ratio: 5.0, delay: 0.1}
