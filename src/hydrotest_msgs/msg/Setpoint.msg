# Reference of the table motion at control step `step` (z1d and its derivatives).
# Units and frames as in TableState.

std_msgs/Header header
uint64 step
float64[6] position      # z1d (m, rad)
float64[6] velocity      # z2d (m/s, rad/s)
float64[6] acceleration  # z3d (m/s^2, rad/s^2)
float64[6] jerk          # dz3d/dt (m/s^3, rad/s^3)
