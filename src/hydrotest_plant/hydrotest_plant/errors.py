"""Exceptions of the plant node. Messages name the parameter and the allowed values."""


class PlantConfigError(ValueError):
    """A plant parameter is out of range or inconsistent."""
