"""Exceptions of the rig model. Messages name the file, the field and the allowed range."""


class RigFileError(ValueError):
    """A rig file is malformed: unknown or missing key, wrong unit, out-of-range value."""


class KinematicsError(ArithmeticError):
    """Forward kinematics did not converge (lengths outside the workspace or singular pose)."""


class StateError(ValueError):
    """A state or command vector has the wrong shape or non-finite entries."""
