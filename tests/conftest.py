"""Fixtures shared by several test modules."""

import pytest
from browser_support import CHROMIUM, FLAGS

# a skip is a failure unless /usr/bin/chromium is missing (tests/skip_guard.py)
pytest_plugins = ["skip_guard"]


@pytest.fixture(scope="session")
def browser():
    """Debian chromium driven by playwright (system binary: nothing is downloaded)."""
    from playwright import sync_api  # required (test extra): a missing one fails

    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()
