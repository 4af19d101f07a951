import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
sys.path.insert(0, str(Path(__file__).parent))          # tests/synth.py, the independent generator

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
