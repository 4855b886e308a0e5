"""``python -m ae2ctl``."""

import sys

from .cli import main

sys.exit(main())
