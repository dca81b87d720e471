"""Fixtures shared by several test modules."""

import pytest
from browser_support import CHROMIUM, FLAGS


@pytest.fixture(scope="session")
def browser():
    """Debian chromium driven by playwright (system binary: nothing is downloaded)."""
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()
