"""hydrotest_ros: the ROS 2 layer shared by the hydrotest nodes (topics, QoS, conversions, main)."""
