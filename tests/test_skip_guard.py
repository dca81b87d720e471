"""The CI check (tests/skip_guard.py): a test module or test that skips for a missing
required dependency fails; only a missing /usr/bin/chromium may skip."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

HERE = Path(__file__).parent

PROBES = {
    "test_probe_module.py": """
        import pytest
        pytest.importorskip("dartpy_is_not_installed")
        def test_x():
            pass
    """,
    "test_probe_tests.py": """
        import pytest
        from browser_support import CHROMIUM
        def test_other_reason():
            pytest.skip("meshcat not importable")
        @pytest.mark.skipif(True, reason="Debian chromium not installed at /no/such/chromium")
        def test_wrong_path():
            pass
        @pytest.mark.skipif(True, reason=f"Debian chromium not installed at {CHROMIUM}")
        def test_browser():
            pass
        def test_runs():
            pass
    """,
}


def test_skips_fail_unless_chromium_is_missing(tmp_path):
    for name, code in PROBES.items():
        (tmp_path / name).write_text(textwrap.dedent(code))
    # no third-party plugins in the probe run (faster; the guard is loaded with -p)
    env = dict(os.environ, PYTHONPATH=str(HERE), PYTEST_DISABLE_PLUGIN_AUTOLOAD="1")
    proc = subprocess.run([sys.executable, "-m", "pytest", "-p", "skip_guard",
                           "-p", "no:cacheprovider", "--continue-on-collection-errors",
                           "-rA", str(tmp_path)],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    out = proc.stdout
    assert proc.returncode == 1, out
    assert "ERROR test_probe_module.py" in out and "dartpy_is_not_installed" in out
    assert "FAILED test_probe_tests.py::test_other_reason" in out
    assert "ERROR test_probe_tests.py::test_wrong_path" in out  # a skip mark: set-up error
    assert "PASSED test_probe_tests.py::test_runs" in out
    assert "only a missing /usr/bin/chromium may skip" in out
    if os.path.exists("/usr/bin/chromium"):  # installed: even the browser skip fails
        assert "ERROR test_probe_tests.py::test_browser" in out
    else:
        assert "SKIPPED" in out and "test_browser" in out
