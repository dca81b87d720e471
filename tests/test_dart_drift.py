"""Notebook 07's "How soon nominal fails": the committed rows are the current code's,
and what the notebook reads out of them holds."""

from __future__ import annotations

import pytest

pytest.importorskip("dartpy")

from ismpc_edu.studies.dart_drift import PUSHES, dart_drift_row, load_drift  # noqa: E402


def test_committed_rows_cover_the_pushes_and_one_reruns_equal():
    rows = load_drift()
    assert [r["w"] for r in rows] == list(PUSHES)
    stored = next(r for r in rows if r["w"] == 0.4)
    again = dart_drift_row(0.4)
    assert again == {k: stored[k] for k in again}


def test_what_notebook_07_reads_out_of_the_drift_rows():
    rows = {r["w"]: r for r in load_drift()}
    big = [r for w, r in rows.items() if w >= 0.1]
    # the robot goes infeasible when the LIP does and when Eq. (10) says
    assert all(abs(r["dart_first_infeasible_s"] - r["lip_first_infeasible_s"]) <= 0.05
               for r in big)
    assert all(abs(r["dart_first_infeasible_s"] - r["predicted_s"]) <= 0.1 for r in big)
    # ... and falls about a second later
    assert all(0.4 <= r["dart_fall_s"] - r["dart_first_infeasible_s"] <= 2.0 for r in big)
    # near the threshold: the LIP absorbs the push for seconds or for good, the robot
    # goes infeasible within two seconds and falls
    for w in PUSHES[:2]:
        lip = rows[w]["lip_first_infeasible_s"]
        assert lip is None or lip > 3.0
        assert rows[w]["dart_first_infeasible_s"] < 2.0 and rows[w]["dart_fall_s"] is not None
