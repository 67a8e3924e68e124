import sys
from pathlib import Path

# tests import their helpers (casebuilder) by name
sys.path.insert(0, str(Path(__file__).parent))
