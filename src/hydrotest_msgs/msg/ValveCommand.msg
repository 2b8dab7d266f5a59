# Servovalve command answering the TableState of the same step. The plant (or
# driver) holds it over the control period (zero-order hold).

std_msgs/Header header   # stamp: copied from the TableState answered
uint64 step              # step of the TableState answered
float64[] command        # valve input u_i (V), length l, within +/- the valve's command limit
bool saturated           # true if the control law asked for more than the command limit
