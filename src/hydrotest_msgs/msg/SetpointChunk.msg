# A block of `count` consecutive references, steps start_step .. start_step + count - 1,
# streamed ahead of the clock. Arrays are sample-major: element [6 * j + dof] is
# sample j, degree of freedom dof. Units and frames as in Setpoint.

std_msgs/Header header
uint64 start_step        # step of the first sample
float64 dt               # control period of the samples (s)
uint32 count             # number of samples in this chunk
uint64 total_steps       # length of the whole test signal in steps
bool last                # true on the chunk that ends the signal
float64[] position       # count x 6
float64[] velocity       # count x 6
float64[] acceleration   # count x 6
float64[] jerk           # count x 6
