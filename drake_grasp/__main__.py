"""`python -m drake_grasp`: the same command line as `drake-grasp`."""

import sys

from .cli import main

sys.exit(main())
