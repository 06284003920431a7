"""``python -m study``: the command line."""

import sys

from study.app.cli import main

sys.exit(main())
