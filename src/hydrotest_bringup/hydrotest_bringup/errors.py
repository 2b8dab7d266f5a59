"""Exceptions of hydrotest_bringup. Messages say what was asked and what exists."""


class ExecutableNotFoundError(LookupError):
    """`hydrotest run PKG EXE`: the package or its executable is not installed."""


class BagExistsError(FileExistsError):
    """The bag directory exists and the writer was not told to overwrite it."""


class BagError(ValueError):
    """A bag is malformed, or a topic or message does not fit what was declared."""


class SchemaError(LookupError):
    """A message definition (share/<pkg>/msg/<Type>.msg) or its type hash cannot be found."""


class GraphError(RuntimeError):
    """The graph could not be brought up or did not complete the run."""
