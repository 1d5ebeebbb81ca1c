"""`python -m study sweep|bench ...` (what `cargo xtask sweep` runs)."""

import sys

from .cli import main

sys.exit(main())
