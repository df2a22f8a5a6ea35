"""python -m app == texlab."""

import sys

from app import phases  # first: start-up phases are timed from here (texlab bench)
from app.cli import main

status = main()
phases.report()
sys.exit(status)
