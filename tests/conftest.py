"""Fixtures shared by several test modules, and how ``./dev test`` splits the suite.

``./dev test`` runs pytest-xdist with ``--dist loadgroup``: each module is one unit of work
(its module-scoped fixtures, e.g. the DART runs, are built once, on one worker), and the
modules of a :data:`SHARED_STATE` group run one after another on the same worker.
"""

import pytest
from browser_support import CHROMIUM, FLAGS

# a skip is a failure unless /usr/bin/chromium is missing (tests/skip_guard.py)
pytest_plugins = ["skip_guard"]

#: Modules that touch the same state outside their ``tmp_path``, by group: ``./dev lab``
#: (test_dev_lab) rewrites the Jupyter and Voila configuration in ``.venv`` that every
#: Jupyter or Voila server started by the others reads when it starts.
SHARED_STATE = {
    "jupyter": ("test_dev_lab", "test_loopback", "test_browser_lab", "test_browser_lab_layout",
                "test_browser_dart_live", "test_browser_layout", "test_browser_live_figure",
                "test_configure_env", "test_configure_jupyter", "test_parameter_errors"),
}
_GROUP_OF = {module: group for group, modules in SHARED_STATE.items() for module in modules}


def pytest_collection_modifyitems(config, items):
    for item in items:
        module = item.path.stem
        item.add_marker(pytest.mark.xdist_group(_GROUP_OF.get(module, module)))


@pytest.fixture(scope="module")
def browser():
    """Debian chromium driven by playwright (system binary: nothing is downloaded).

    One per module, closed with it: a playwright left open for the session would make
    every later module on the same xdist worker that starts its own (``bench --browser``
    in test_browser_bench_lab) run inside its event loop, which playwright refuses."""
    from playwright import sync_api  # required (test extra): a missing one fails

    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()
