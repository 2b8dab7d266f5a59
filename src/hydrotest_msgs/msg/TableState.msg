# State of the test table at control step `step`, published by the plant (or a
# real rig's driver) once per control period. The controller answers every
# TableState with one ValveCommand carrying the same step.
# Frames: R inertial, right-handed, z up (REP-103). Angles are Bryant (Cardan)
# angles x-y'-z'' (R = Rx(phi) Ry(theta) Rz(psi)), not ROS roll-pitch-yaw.

std_msgs/Header header   # stamp: rig (simulated or wall) time of this step; frame_id: R frame name
uint64 step              # control step k, t = k * dt; everything is keyed by step, never by float time

float64[6] position      # z1 = [x, y, z] of P in R (m), [phi, theta, psi] (rad)
float64[6] velocity      # z2 = d/dt position (m/s; rad/s as Bryant-angle rates, not body rates)
float64[6] acceleration  # z3 = d2/dt2 position (m/s^2; rad/s^2)
float64[] pressure       # load pressure difference p_i = p_A - p_B per actuator (Pa), length l
float64[] spool          # valve spool positions x_vi (m), length l; empty when not measured

uint8 SUPERVISOR_ACTIVE=0   # tracking the test reference
uint8 SUPERVISOR_HOLD=1     # a hold limit tripped: the controller ramps its reference to rest at home
uint8 SUPERVISOR_STOPPED=2  # limit, watchdog or stop service: valves at null until re-armed
uint8 supervisor            # the driver's supervisor state (0 for a driver without a supervisor)
