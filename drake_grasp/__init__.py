"""drake-grasp: visually guided grasping with a Barrett hand, in conformal geometric algebra."""

from importlib import metadata

#: The installed distribution's version (pyproject.toml is its one source).
__version__ = metadata.version("drake-grasp")
