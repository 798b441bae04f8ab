"""``python -m spectral``: the command line."""

import sys

from spectral.cli import main

if __name__ == "__main__":
    sys.exit(main())
