import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def mjatt_cmd():
    """argv prefix that runs the CLI of this checkout with this interpreter."""
    return [sys.executable, "-m", "mjatt.cli"]
