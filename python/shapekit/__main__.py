"""``python -m shapekit``: the command line (see :mod:`shapekit.cli`)."""

import sys

from .cli import main

sys.exit(main())
