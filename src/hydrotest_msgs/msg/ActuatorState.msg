# Sensor-level state per actuator at control step `step`: what a real rig
# measures (LVDT length and velocity, chamber pressures, spool position).
# A real driver may publish only this; forward kinematics in hydrotest_model
# recovers the table pose from the lengths. All arrays have length l.

std_msgs/Header header   # stamp: rig time of this step
uint64 step              # control step k, as in TableState

float64[] length         # joint-to-joint actuator length (m)
float64[] velocity       # actuator elongation rate (m/s)
float64[] pressure_a     # chamber A pressure (Pa); symmetric model: (p0 + p) / 2
float64[] pressure_b     # chamber B pressure (Pa); symmetric model: (p0 - p) / 2
float64[] spool          # valve spool position x_vi (m); empty when not measured
