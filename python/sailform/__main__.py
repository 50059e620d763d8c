"""``python -m sailform``: the command line (see :mod:`sailform.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
