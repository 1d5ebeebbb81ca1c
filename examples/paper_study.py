#!/usr/bin/env python3
"""The paper's study through the FMUs (run by `cargo xtask paper`): `study.paper`.

    python examples/paper_study.py RESULTS [--fmu-dir target/fmu] [--cosim target/release/cosim]
                                   [--seeds 5] [--stop 600] [--jobs N] [--no-sensitivity]

writes the figures, their CSVs, summary.md and comparison.md into RESULTS, and every
run's description and record into RESULTS/runs/ (see study/paper.py).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from study.paper import main  # noqa: E402

if __name__ == "__main__":
    main()
