"""Multi-step exercises: solutions score full points, usual mistakes are caught, and the
nbgrader workflow (student version without solutions, autograding) gives the right scores."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.course.exercises import multistep as ms
from ismpc_edu.course.exercises.solutions_source import load_solutions

SOLUTIONS = load_solutions("multistep").SOLUTIONS

STEPS = [(e, s) for e, steps in SOLUTIONS.items() for s in steps]


def test_at_least_three_exercises_of_several_steps_each_with_hints():
    assert len(ms.EXERCISES) >= 3
    assert set(SOLUTIONS) == set(ms.EXERCISES)
    for key, ex in ms.EXERCISES.items():
        assert len(ex.steps) >= 3, key
        assert [s.key for s in ex.steps] == list(SOLUTIONS[key])
        assert all(s.hints and s.points > 0 for s in ex.steps)


@pytest.mark.parametrize(("exercise", "step"), STEPS)
def test_solution_scores_the_step_points(exercise, step):
    res = ms.check_step(exercise, step, SOLUTIONS[exercise][step])
    assert res.ok, res.message
    assert res.points == res.max_points == ms.EXERCISES[exercise].step(step).points > 0
    assert "points" in res._repr_html_()


@pytest.mark.parametrize(("exercise", "step"), STEPS)
def test_unfinished_step_scores_zero(exercise, step):
    def stub(*_a):
        raise NotImplementedError

    res = ms.check_step(exercise, step, stub)
    assert not res.ok and res.points == 0.0 and "not done yet" in res.message


def test_widened_box_is_named_as_the_mistake():
    res = ms.check_step("restricted_zmp", "restricted_bounds",
                        lambda lo, hi, R: (np.asarray(lo) - R, np.asarray(hi) + R))
    assert not res.ok and "shrinks" in res.message


def test_empty_time_d_over_r_is_named():
    res = ms.check_step("restricted_zmp", "empty_time", lambda r, d: d / r)
    assert not res.ok and "twice too late" in res.message
    assert "d / (2 r)" not in res.message  # the diagnosis, not the answer


def test_r_interval_with_prop2_gamma_is_named():
    def wrong(g, dm, v):
        b = restriction_slope_bounds(g, dm, 2, v)
        return b.r_min, b.r_max

    res = ms.check_step("tune_r", "r_interval", wrong)
    assert not res.ok and "Prop. 2" in res.message


def test_choose_r_printed_bound_loses_feasibility_in_closed_loop():
    """r_min of Eq. (22) as printed is below the exact bound of this QP: the worst-case
    adversary breaks recursive feasibility, and the check says so with the counts."""
    g, dm = ms.TUNE_GAIT, ms.TUNE_DELTA_MAX
    res = ms.check_step("tune_r", "choose_r",
                        lambda gait, d: restriction_slope_bounds(gait, d, 1).r_min)
    assert not res.ok
    assert res.details["lost_feasibility"] > 0
    exact = restriction_slope_bounds(g, dm, 1, form="exact").r_min
    assert res.details["r"] < exact
    assert "too small for this QP" in res.message
    # the answer is not given away: neither the exact bound nor its call
    assert f"{exact:.4f}" not in res.message and f"{exact:.3f}" not in res.message
    assert "r_min_exact" not in res.details and "form=" not in res.message


#: what the solutions' docstrings and the old hints said: the answers themselves
ANSWER_TEXT = ("d / (2 r)", "d / (2.0 * r)", "e^{eta delta} / eta^2", "a b / (a a)",
               "exact-form", "form='exact'", 'form="exact"', "0.0904",
               "r * np.asarray(t)", "lower + R, upper - R", "np.exp(-eta * delta * np.arange",
               "(x_u - x_z + w_m / eta^2)")


def test_feedback_never_prints_the_answer():
    """Every known-mistake diagnosis and every hint leaves the answer to the student."""
    import ast
    import inspect

    texts = [h for ex in ms.EXERCISES.values() for st in ex.steps for h in st.hints]
    tree = ast.parse(inspect.getsource(ms))
    for node in ast.walk(tree):  # the messages of every mistakes=[(message, f), ...]
        if isinstance(node, ast.keyword) and node.arg == "mistakes":
            texts += [ast.literal_eval(t.elts[0]) for t in node.value.elts]
    assert len(texts) > 25
    for text in texts:
        for answer in ANSWER_TEXT:
            assert answer not in text, f"{answer!r} given away in {text!r}"


def test_choose_r_above_r_max_violates_17():
    res = ms.check_step("tune_r", "choose_r", lambda gait, d: 1.0)
    assert not res.ok and "Eq. (17)" in res.message


def test_assembled_qp_with_a_wrong_rhs_gives_another_solution():
    def wrong(xu, xz, wm, tail, gait):
        a = np.exp(-gait.eta * gait.delta * np.arange(gait.C))
        gain = gait.eta / (1 - np.exp(-gait.eta * gait.delta))
        return a, -tail + gain * (xu - xz)  # w_m forgotten

    res = ms.check_step("stability_constraint", "stability_constraint", wrong)
    assert not res.ok and ("differs" in res.message or "infeasible" in res.message)


def test_unknown_exercise_or_step_is_a_parameter_error():
    with pytest.raises(ParameterError, match="exercise must be one of"):
        ms.check_step("nope", "x", None)
    with pytest.raises(ParameterError, match="step must be one of"):
        ms.check_step("tune_r", "nope", None)


def test_hints_render_as_collapsed_blocks():
    h = ms.hints("restricted_zmp", "restricted_bounds")
    page = h._repr_html_()
    assert page.count("<details>") == len(h.hints) >= 2
    assert "Hint 1" in repr(h)


# ------------------------------------------------------------------ nbgrader workflow
def _fill(nb, answers: dict[str, str]):
    """Put ``answers[step]`` (source) into the solution cell of each named step."""
    for cell in nb.cells:
        meta = cell.metadata.get("nbgrader", {})
        if meta.get("solution"):
            step = meta["grade_id"].rsplit("_answer", 1)[0]
            for key, src in answers.items():
                if step.endswith("_" + key):
                    cell.source = src
    return nb


def _solution_code(exercise: str, step: str) -> str:
    from ismpc_edu.course.exercises.grading import solution_source

    return "\n".join(line for line in solution_source(exercise, step).splitlines()
                     if "### BEGIN SOLUTION" not in line and "### END SOLUTION" not in line)


# nbgrader's own gradebook code warns about SQLAlchemy session handling: grade() hides
# it, and any that escapes fails the test
@pytest.mark.filterwarnings("error:Object of type:Warning")
def test_nbgrader_student_version_and_grading(tmp_path, capfd):
    """generate (CLI): the student notebook has no solution code; grade: a correct
    submission scores every point (API), a wrong one exactly the steps it got right
    (CLI, JSON out)."""
    import nbformat

    from ismpc_edu.cli.main import main
    from ismpc_edu.course.exercises.grading import grade

    assert main(["course", "generate", "--dir", str(tmp_path / "course"), "--json"]) == 0
    student_nb = Path(json.loads(capfd.readouterr().out)["student_notebook"])
    text = student_nb.read_text()
    assert "raise NotImplementedError()" in text
    for exercise, step in STEPS:
        body = _solution_code(exercise, step).splitlines()[-1].strip()
        assert body not in text, f"solution of {step} leaked into the student version"
    # nor the solutions' docstrings and comments (they state the formulas)
    release = "".join(p.read_text() for p in student_nb.parent.rglob("*") if p.is_file())
    for answer in ANSWER_TEXT:
        assert answer not in release, f"{answer!r} leaked into the student release"
    # the check: the instructor's source notebook does carry them (the test can fail)
    source = (tmp_path / "course" / "source").rglob("*.ipynb")
    assert "raise NotImplementedError()" not in "".join(p.read_text() for p in source)
    total = sum(e.points for e in ms.EXERCISES.values())

    correct = _fill(nbformat.read(student_nb, as_version=4),
                    {s: _solution_code(e, s) for e, s in STEPS})
    good_path = tmp_path / "good.ipynb"
    nbformat.write(correct, good_path)
    good = grade(tmp_path / "course", "alice", good_path)
    assert good.max_score == total
    assert good.score == total, good.steps

    answers = {s: _solution_code(e, s) for e, s in STEPS}
    answers["restricted_bounds"] = (
        "def restricted_bounds(lower, upper, R):\n"
        "    return np.asarray(lower) - R, np.asarray(upper) + R\n")
    answers["choose_r"] = (
        "def choose_r(gait, delta_max):\n"
        "    lo, hi = r_interval(gait, delta_max, 0.4)\n"
        "    return lo\n")
    del answers["min_norm"]  # left as the stub
    wrong = _fill(nbformat.read(student_nb, as_version=4), answers)
    bad_path = tmp_path / "bad.ipynb"
    nbformat.write(wrong, bad_path)
    assert main(["course", "grade", "--dir", str(tmp_path / "course"), "--student", "bob",
                 "--submission", str(bad_path), "--json"]) == 0
    printed = capfd.readouterr()
    bad = json.loads(printed.out)
    # the grading prints its result only: no kernel warning (IPC), no SAWarning
    assert "without encryption" not in printed.err and "Warning" not in printed.err, \
        printed.err[-2000:]
    lost = sum(ms.EXERCISES[e].step(s).points for e, s in
               [("restricted_zmp", "restricted_bounds"), ("tune_r", "choose_r"),
                ("stability_constraint", "min_norm")])
    assert bad["student"] == "bob" and bad["max_score"] == total
    assert bad["score"] == total - lost, bad["steps"]
    assert bad["steps"]["restricted_zmp_restricted_bounds"]["score"] == 0.0
    assert bad["steps"]["restricted_zmp_linear_restriction"]["score"] == 1.0


def test_cli_grade_without_a_generated_course_is_a_clear_error(tmp_path, capsys):
    from ismpc_edu.cli.main import main

    code = main(["course", "grade", "--dir", str(tmp_path), "--student", "alice",
                 "--submission", str(tmp_path / "x.ipynb")])
    assert code == 2
    assert "course generate" in capsys.readouterr().err


# ------------------------------------------------------------------ notebook 09
NB09 = Path(__file__).resolve().parents[1] / "notebooks" / "09_exercises.ipynb"


def test_notebook_09_is_built_from_the_exercises():
    """The committed notebook is what :func:`student_notebook` writes (regenerate with
    ``python -m ismpc_edu.course.exercises.notebook``): every step's prompt, hints, stub and
    check, and no solution."""
    import nbformat

    from ismpc_edu.course.exercises.notebook import student_notebook

    committed = nbformat.read(NB09, as_version=4)
    want = student_notebook()
    assert [(c.cell_type, c.source) for c in committed.cells] == \
        [(c.cell_type, c.source) for c in want.cells]
    text = "\n".join(c.source for c in committed.cells)
    for exercise, step in STEPS:
        assert f'board.check_step("{exercise}", "{step}", {step})' in text
        body = _solution_code(exercise, step).splitlines()[-1].strip()
        assert body not in text, f"solution of {step} in notebook 09"
    assert text.count("<details>") == sum(len(s.hints) for e in ms.EXERCISES.values()
                                          for s in e.steps)


def test_notebook_09_solved_scores_every_point(tmp_path):
    """Notebook 09 with each stub replaced by the tested solution, run in a kernel: every
    check says right and the scoreboard reads 19 / 19 (the cells call the right checks
    with the right functions, and later steps find the earlier functions)."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(NB09, as_version=4)
    answers = {s: _solution_code(e, s) for e, s in STEPS}
    filled = 0
    for cell in nb.cells:
        for key, src in answers.items():
            if cell.cell_type == "code" and cell.source.startswith(f"def {key}("):
                cell.source = src
                filled += 1
    assert filled == len(STEPS)
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    texts = [o.get("text", "") for c in nb.cells for o in c.get("outputs", [])]
    htmls = [o.get("data", {}).get("text/html", "") for c in nb.cells
             for o in c.get("outputs", [])]
    total = sum(e.points for e in ms.EXERCISES.values())
    assert any(f"{total:g} / {total:g} points, {len(STEPS)} of {len(STEPS)} steps right" in t
               for t in texts), texts[-3:]
    checks = [h for h in htmls if "points</i>" in h]
    assert len(checks) == len(STEPS) and all("✔ right" in h for h in checks)


def test_scoreboard_keeps_the_latest_result_of_each_step():
    from ismpc_edu.course.exercises import Scoreboard

    board = Scoreboard()
    assert board.points == 0.0 and "0 / 19 points, 0 of 10 steps right" in board.widget.value
    wrong = board.check_step("restricted_zmp", "empty_time", lambda r, d: d / r)
    assert not wrong.ok and board.points == 0.0 and "✘" in board.widget.value
    right = board.check_step("restricted_zmp", "empty_time",
                             SOLUTIONS["restricted_zmp"]["empty_time"])
    assert right.ok and board.points == 2.0  # replaced, not added
    board.check_step("stability_constraint", "stability_weights",
                     SOLUTIONS["stability_constraint"]["stability_weights"])
    assert board.summary() == "3 / 19 points, 2 of 10 steps right"
    assert "3 / 19 points" in board.widget.value
    with pytest.raises(ParameterError, match="step must be one of"):
        board.check_step("tune_r", "nope", None)
