"""Make ``tests/contextual.py`` importable when this folder is run on its own (``pytest tests/baselines``)."""

import sys
from pathlib import Path

TESTS = str(Path(__file__).resolve().parents[1])
if TESTS not in sys.path:
    sys.path.insert(0, TESTS)
