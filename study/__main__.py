"""`python -m study sweep|bench ...` (what `cargo xtask sweep` runs)."""

import sys

from .cli import main

if __name__ == "__main__":  # not in the worker processes that re-import the main module
    sys.exit(main())
