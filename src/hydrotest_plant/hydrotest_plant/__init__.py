"""hydrotest_plant: the emulated rig as a ROS 2 node (a thin wrapper around hydrotest_model)."""
