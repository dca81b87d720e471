import re
from pathlib import Path

import pytest

from ismpc_edu.studies.paper_check import claim_study, section_iv_checks


def test_section_iv_table_flags_the_known_disagreements():
    checks = {c.what: c for c in section_iv_checks()}
    assert checks["push: r from Eq. (22), Delta^max = 0.08"].agrees
    assert not checks["ramps: r from Eq. (23), Delta^max = 0.28"].agrees
    assert not checks["push: r <= d / (2 T_c) (Eq. 20)"].agrees
    assert "0.0593" in checks["ramps: r from Eq. (23), Delta^max = 0.28"].ours


def test_claims_nominal_fails_robust_survives_and_guarantee_where_satisfiable():
    runs = claim_study(duration=10.0)
    get = {(r.scenario, r.controller, r.control_dt, r.control_horizon, r.form): r for r in runs}
    for sc in ("push", "ramps"):
        nominal = get[(sc, "nominal", 0.01, 1.0, "paper")]
        robust = get[(sc, "robust", 0.01, 1.0, "paper")]
        assert not nominal.internally_stable and nominal.zmp_left_foot
        assert robust.internally_stable and not robust.zmp_left_foot
        assert robust.infeasible_steps == 1000  # r > d / (2 T_c)
    exact = get[("ramps", "robust", 0.05, 0.2, "exact")]
    paper = get[("ramps", "robust", 0.05, 0.2, "paper")]
    assert exact.satisfiable and exact.class_member
    assert exact.infeasible_steps == 0
    assert paper.infeasible_steps > 0  # the printed bound is not sufficient
    assert not get[("push", "robust", 0.05, 0.2, "paper")].class_member


_NUMBER = re.compile(r"-?\d+\.\d+(?:e[+-]\d+)?|-?\d+e[+-]\d+")


def _split_numbers(text: str) -> tuple[list[str], list[float]]:
    """The text with every decimal number replaced by a mark, and the numbers."""
    numbers = [float(m) for m in _NUMBER.findall(text)]
    return _NUMBER.split(text), numbers


def test_docs_paper_check_is_up_to_date():
    """docs/paper_check.md is generated: regenerate it if this fails
    (``python -m ismpc_edu.studies.paper_check > docs/paper_check.md``).

    The words, counts and flags must match exactly; the decimals to within the precision
    they are printed at (one unit of the last printed digit), so that a CPU with another
    vector path (which moves the float64 rounding) still passes, while a changed result
    does not."""
    from ismpc_edu.studies.paper_check import markdown

    committed = (Path(__file__).resolve().parents[1] / "docs" / "paper_check.md").read_text()
    words_now, nums_now = _split_numbers(markdown().strip())
    words_doc, nums_doc = _split_numbers(committed.strip())
    assert words_now == words_doc
    assert len(nums_now) == len(nums_doc)
    for now, doc in zip(nums_now, nums_doc, strict=True):
        assert now == pytest.approx(doc, rel=1e-2, abs=1e-12), (now, doc)


def test_roundoff_margins_print_as_zero():
    from ismpc_edu.studies.paper_check import ROUNDOFF_TOL_M, format_margin

    assert format_margin(-9.76e-18) == format_margin(3.47e-18) == "0"
    assert format_margin(-2 * ROUNDOFF_TOL_M) == "-2.00e-12"
    assert format_margin(-1.99e-2) == "-1.99e-02"
