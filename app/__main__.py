"""python -m app == texlab."""

import sys

from app.cli import main

sys.exit(main())
