"""``python -m shapekit.cli``: the command line, as ``python -m shapekit``."""

import sys

from . import main

sys.exit(main())
