"""A pytest plugin (loaded by conftest.py): a skipped test is a failure, unless the skip
says that Debian chromium is missing at /usr/bin/chromium and it really is.

Required dependencies (dartpy, meshcat, playwright, ...) are pinned in pyproject.toml: if
one is missing the install is broken, and an ``importorskip`` would hide it.
"""

from __future__ import annotations

import os

import pytest
from browser_support import CHROMIUM


def allowed(reason: str) -> bool:
    """The one skip allowed: the browser tests when /usr/bin/chromium is missing."""
    return CHROMIUM in reason and not os.path.exists(CHROMIUM)


def _reason(report) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        return str(longrepr[2])
    return str(longrepr)


def _fail(report, what: str) -> None:
    reason = _reason(report)
    if report.skipped and not hasattr(report, "wasxfail") and not allowed(reason):
        report.outcome = "failed"
        report.longrepr = (f"{what} was skipped ({reason}); only a missing {CHROMIUM} may "
                           "skip a test: a required dependency is missing or broken")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    _fail(outcome.get_result(), item.nodeid)


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    _fail(outcome.get_result(), collector.nodeid)
