"""Where the project's own files are, for tests (an importable module, unlike conftest.py)."""
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
CONFIG_DIR = REPO_ROOT / "config"
