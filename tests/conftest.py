"""Shared test settings: a reproducible hypothesis profile, and a fresh cache directory
(so no test reads an object model or target catalogue that an earlier version wrote)."""

import os
import tempfile

from hypothesis import settings

settings.register_profile("drake_grasp", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("drake_grasp")

os.environ["DRAKE_GRASP_CACHE"] = tempfile.mkdtemp(prefix="drake_grasp_test_cache_")
