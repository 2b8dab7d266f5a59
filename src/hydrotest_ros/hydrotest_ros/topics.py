"""Topic names and QoS of the hydrotest graph: the contract a real valve driver honours.

Control topics are reliable with KEEP_ALL history: a sample stays in the
publisher's history until every reliable reader has acknowledged it, and a
publisher that outruns a slow reader (a recorder under load) blocks instead of
dropping (the loop slows down, it never loses a message; DESIGN.md section 4).
KEEP_LAST with any depth drops silently once a reader lags by more than the depth.
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

NAMESPACE = '/hydrotest'
TABLE_STATE = f'{NAMESPACE}/table_state'
ACTUATOR_STATE = f'{NAMESPACE}/actuator_state'
VALVE_COMMAND = f'{NAMESPACE}/valve_command'
SETPOINT = f'{NAMESPACE}/setpoint'
SETPOINT_CHUNK = f'{NAMESPACE}/setpoint_chunk'
CONTROLLER_READY = f'{NAMESPACE}/controller_ready'
ARM_SERVICE = f'{NAMESPACE}/arm'
STOP_SERVICE = f'{NAMESPACE}/stop'
CLOCK = '/clock'
DIAGNOSTICS = '/diagnostics'
PARAMETER_EVENTS = '/parameter_events'

CONTROL_QUEUE_DEPTH = 1000
"""Depth hint of the control topics (ignored by KEEP_ALL; recorded in bag metadata)."""

CONTROL_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_ALL,
    depth=CONTROL_QUEUE_DEPTH,
    durability=DurabilityPolicy.VOLATILE,
)
"""QoS of table_state, actuator_state, valve_command and setpoint."""

CHUNK_HISTORY_DEPTH = 32
"""SetpointChunks the publisher keeps for late readers (and a reader queues): the setpoint
node's lead window (lead_chunks, at most CHUNK_HISTORY_DEPTH - 2) plus the chunk the plant
is in and the one before (hydrotest_setpoints.setpoint_node)."""

CHUNK_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_LAST,
    depth=CHUNK_HISTORY_DEPTH,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
"""QoS of setpoint_chunk: the reference is latched (transient local) with a bounded history:
the setpoint node publishes a chunk only when the plant's /clock brings it within its lead
window, so the newest CHUNK_HISTORY_DEPTH chunks hold the part of the test from the plant's
step on, and a controller or plant restarted during a run gets that part again (KEEP_ALL
kept the whole test in the publisher, for ever). Reliable: with the lead smaller than the
depth, no reader that keeps up with the plant falls behind by a whole history. Volatile
readers (the recorder) match it too and get the chunks published after they joined."""

READY_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
"""QoS of controller_ready: latched, so that a plant or driver started later (or a second
time) learns at once whether a controller is ready."""

TOPIC_TYPES = {
    TABLE_STATE: 'hydrotest_msgs/msg/TableState',
    ACTUATOR_STATE: 'hydrotest_msgs/msg/ActuatorState',
    VALVE_COMMAND: 'hydrotest_msgs/msg/ValveCommand',
    SETPOINT: 'hydrotest_msgs/msg/Setpoint',
    SETPOINT_CHUNK: 'hydrotest_msgs/msg/SetpointChunk',
    CONTROLLER_READY: 'hydrotest_msgs/msg/ControllerReady',
    CLOCK: 'rosgraph_msgs/msg/Clock',
    DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
    PARAMETER_EVENTS: 'rcl_interfaces/msg/ParameterEvent',
}
"""Every topic of the graph and its type. Each of these types starts with a stamp (a
std_msgs/Header or a builtin_interfaces/Time). The recorder logs by it, except for
/parameter_events, which rclpy stamps with the wall clock: that one is logged at the
recorder's own time (hydrotest_ros.time_base)."""

WALL_STAMPED_TOPICS = (PARAMETER_EVENTS,)
"""Topics whose stamps come from rclpy's own clock, not from the run's time base."""

CONTROL_TOPICS = (TABLE_STATE, ACTUATOR_STATE, VALVE_COMMAND, SETPOINT, SETPOINT_CHUNK)
"""The topics whose payloads are deterministic in lockstep (DESIGN.md section 4)."""
