"""A student's running score over the multi-step exercises, as a widget (notebook 09).

::

    board = Scoreboard()
    board                                    # the table: every step, points so far
    board.check_step("restricted_zmp", "restricted_bounds", restricted_bounds)

``check_step`` is :func:`ismpc_edu.course.exercises.multistep.check_step` (the same checks and
points as the graded nbgrader assignment) and updates every view of the table.
"""

from __future__ import annotations

import html
from typing import Any

from ismpc_edu.course.exercises.multistep import EXERCISES, StepResult, check_step


class Scoreboard:
    """Points earned per step of :data:`~ismpc_edu.course.exercises.multistep.EXERCISES`.

    Attributes
    ----------
    results : dict
        ``{(exercise, step): StepResult}`` of the latest check of each step.
    widget : ipywidgets.HTML
        The table; displaying the scoreboard displays it.
    """

    def __init__(self) -> None:
        import ipywidgets as widgets

        self.results: dict[tuple[str, str], StepResult] = {}
        self.widget = widgets.HTML()
        self._refresh()

    @property
    def max_points(self) -> float:
        return float(sum(e.points for e in EXERCISES.values()))

    @property
    def points(self) -> float:
        return float(sum(r.points for r in self.results.values()))

    def check_step(self, exercise: str, step: str, student: Any) -> StepResult:
        """Check ``student`` for one step (see ``check_step``), record it, show it."""
        res = check_step(exercise, step, student)
        self.results[(exercise, step)] = res
        self._refresh()
        return res

    def summary(self) -> str:
        """One line: points earned of the total, and steps right."""
        right = sum(r.ok for r in self.results.values())
        steps = sum(len(e.steps) for e in EXERCISES.values())
        return (f"{self.points:g} / {self.max_points:g} points, {right} of {steps} steps "
                "right")

    def _refresh(self) -> None:
        rows = []
        for ex in EXERCISES.values():
            for i, st in enumerate(ex.steps, 1):
                res = self.results.get((ex.key, st.key))
                mark = ("–" if res is None else "✔" if res.ok else "✘")
                colour = ("#777" if res is None else "#1b7f3b" if res.ok else "#b3261e")
                got = "–" if res is None else f"{res.points:g}"
                rows.append(f"<tr><td>{html.escape(ex.title)}</td><td>{i}. "
                            f"{html.escape(st.title)}</td><td style='color:{colour}'>{mark}"
                            f"</td><td style='text-align:right'>{got} / {st.points:g}</td></tr>")
        cell = "padding:2px 8px"
        self.widget.value = (
            f"<style>.ismpc-score td, .ismpc-score th {{{cell}}}</style>"
            "<table class='ismpc-score' style='border-collapse:collapse;font-size:14px'>"
            "<thead><tr><th style='text-align:left'>exercise</th><th style='text-align:left'>"
            "step</th><th></th><th>points</th></tr></thead><tbody>" + "".join(rows)
            + f"</tbody></table><p><b>{html.escape(self.summary())}</b></p>")

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        return self.widget._repr_mimebundle_(**kwargs)
