"""``python -m icrgraph``: the command line."""

import sys

from icrgraph.cli import main

if __name__ == "__main__":
    sys.exit(main())
