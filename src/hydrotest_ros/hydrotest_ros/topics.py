"""Topic names and QoS of the hydrotest graph: the contract a real valve driver honours.

Control topics are reliable with a deep history, so that in lockstep nothing
is dropped (the loop slows down instead; DESIGN.md section 4).
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

NAMESPACE = '/hydrotest'
TABLE_STATE = f'{NAMESPACE}/table_state'
ACTUATOR_STATE = f'{NAMESPACE}/actuator_state'
VALVE_COMMAND = f'{NAMESPACE}/valve_command'
SETPOINT = f'{NAMESPACE}/setpoint'
SETPOINT_CHUNK = f'{NAMESPACE}/setpoint_chunk'
ARM_SERVICE = f'{NAMESPACE}/arm'
STOP_SERVICE = f'{NAMESPACE}/stop'
CLOCK = '/clock'
DIAGNOSTICS = '/diagnostics'

CONTROL_QUEUE_DEPTH = 1000
"""History depth of the control topics: 0.1 s at 10 kHz, far above what a lockstep graph
keeps in flight (one message per topic per step)."""

CONTROL_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_LAST,
    depth=CONTROL_QUEUE_DEPTH,
    durability=DurabilityPolicy.VOLATILE,
)
"""QoS of table_state, actuator_state, valve_command, setpoint and setpoint_chunk."""
