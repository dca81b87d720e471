"""Shared set-up of the real-browser tests: Debian chromium, headless, never downloaded.

Flags as measured in ``shared/GUIDE.md``; playwright gives each launch a fresh profile.
"""

import os

import pytest

from ismpc_edu.bench.browser_session import CHROMIUM, CHROMIUM_FLAGS

FLAGS = CHROMIUM_FLAGS

MARKS = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM),
                       reason=f"Debian chromium not installed at {CHROMIUM} "
                              "(apt-get install chromium; ./dev test does it)"),
]
