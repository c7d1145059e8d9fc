"""Shared test settings: hypothesis profile for a fast, reproducible suite."""

from hypothesis import settings

settings.register_profile("drake_grasp", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("drake_grasp")
