"""`python -m drake_grasp`: the project's main demonstration."""

import sys

from .demo import main

sys.exit(main())
