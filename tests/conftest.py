"""Workspace-level pytest configuration (see tests/graph/conftest.py for ROS graph fixtures)."""
