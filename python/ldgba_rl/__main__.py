"""``python -m ldgba_rl`` runs the ``ldgba-rl`` command line."""

import sys

from ldgba_rl.cli import main

if __name__ == "__main__":
    sys.exit(main())
