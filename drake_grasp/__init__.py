"""drake-grasp: visually guided grasping with a Barrett hand, in conformal geometric algebra."""

__version__ = "0.1.0"
