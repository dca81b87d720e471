"""Nominal against robust IS-MPC on the DART NAO, side by side (the paper's video).

:func:`compare_dart` runs both controllers on the same scenario and returns the two results
and, when a view supplies one, a page with both robots in one scene.  ``dart/`` imports no
view: :func:`ismpc_edu.viz.dart_recording.compare_dart_page` passes the MeshCat recorders
and the page builder (nominal on the left, +y; robust on the right, -y).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ismpc_edu.core.exceptions import ParameterError, check_range
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.dart.options import DartOptions
from ismpc_edu.dart.simulate_dart import run_dart_scenario
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.sim.scenarios import SCENARIOS

#: columns of :meth:`ComparedRuns.table`, with their headings (units in brackets)
TABLE_COLUMNS = {
    "controller": "controller", "steps_completed": "steps", "distance_m": "distance [m]",
    "infeasible_steps": "infeasible QPs", "fell": "fell", "fall_time": "fall at [s]",
    "mean_lateral_com_offset_mm": "mean lateral CoM offset [mm]",
}


class ComparisonTable(Sequence[dict]):
    """The rows of :meth:`ComparedRuns.table` (one dict per controller): a sequence of
    dicts that prints as an aligned text table and shows as an HTML table in a
    notebook."""

    def __init__(self, rows: list[dict]) -> None:
        self.rows = rows

    def __getitem__(self, i):  # type: ignore[override]
        return self.rows[i]

    def __len__(self) -> int:
        return len(self.rows)

    @staticmethod
    def _cell(v: Any) -> str:
        if v is None:
            return "-"
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    def __str__(self) -> str:
        heads = list(TABLE_COLUMNS.values())
        cells = [[self._cell(r.get(k)) for k in TABLE_COLUMNS] for r in self.rows]
        widths = [max(len(h), *(len(c[j]) for c in cells)) for j, h in enumerate(heads)]
        lines = ["  ".join(h.ljust(w) for h, w in zip(heads, widths, strict=True))]
        lines.append("  ".join("-" * w for w in widths))
        lines += ["  ".join(c.rjust(w) if j else c.ljust(w) for j, (c, w)
                            in enumerate(zip(row, widths, strict=True))) for row in cells]
        return "\n".join(lines)

    __repr__ = __str__

    def _repr_html_(self) -> str:
        from ismpc_edu.sim.tables import rows_html

        return rows_html([{TABLE_COLUMNS[k]: r.get(k) for k in TABLE_COLUMNS}
                          for r in self.rows])


@dataclass
class ComparedRuns:
    """Results of :func:`compare_dart` and the side-by-side MeshCat page.

    In a notebook the object shows its table; :meth:`show` displays the 3D page,
    :meth:`save` writes it to a file (``html`` holds it as a string, a few MB).
    """

    nominal: SimulationResult
    robust: SimulationResult
    html: str = field(repr=False)

    def table(self) -> ComparisonTable:
        """Per run: steps completed, distance, infeasible QPs, fall, lateral CoM offset."""
        rows = []
        for res in (self.nominal, self.robust):
            s = res.summary()
            rows.append({
                "controller": res.extra.get("controller"),
                "steps_completed": s["steps_completed"],
                "distance_m": round(float(res.extra["distance_m"]), 3),
                "infeasible_steps": s["infeasible_steps"],
                "fell": res.extra["fell"], "fall_time": res.extra["fall_time"],
                "mean_lateral_com_offset_mm": round(1000 * s["mean_lateral_com_offset"], 1),
            })
        return ComparisonTable(rows)

    def save(self, path: str | Path) -> Path:
        """Write the side-by-side page (self-contained, works offline) to ``path``."""
        path = Path(path)
        if path.suffix.lower() not in (".html", ".htm"):
            raise ParameterError(f"path must end in .html, got {str(path)!r}")
        if not path.parent.is_dir():
            raise ParameterError(f"path: directory {str(path.parent)!r} does not exist")
        path.write_text(self.html, encoding="utf-8")
        return path

    def show(self, height: int = 480) -> Any:
        """The side-by-side page as a notebook display (an iframe with the page inline)."""
        import html as _html

        from IPython.display import HTML

        # inline iframe (dart/ imports no view module), in a div: IPython warns about a
        # bare <iframe> ("Consider using IPython.display.IFrame"), which takes a URL only
        return HTML(f'<div><iframe srcdoc="{_html.escape(self.html, quote=True)}" '
                    f'style="width:100%;height:{int(height)}px;border:0"></iframe></div>')

    def _repr_html_(self) -> str:
        size = len(self.html.encode("utf-8")) / 1e6
        return (self.table()._repr_html_()
                + f"<p>3D page: {size:.1f} MB; <code>.show()</code> displays it, "
                  "<code>.save('compare.html')</code> writes it.</p>")


def compare_dart(scenario: str = "push", duration: float = 10.0,
                 gait: GaitParams | None = None, robust: RobustParams | None = None,
                 seed: int = 0, progress: bool = False,
                 callbacks: dict[str, Callable[[Any, Any], None]] | None = None,
                 page: Callable[[dict[str, SimulationResult]], str] | None = None,
                 options: DartOptions | None = None) -> ComparedRuns:
    """Run nominal and robust IS-MPC on the DART NAO (same scenario, seed and options).

    ``callbacks`` maps a controller to its per-tick callback (e.g. a MeshCat recorder);
    ``page(runs)`` builds the side-by-side page from the two results (``html`` is ``""``
    without it; :func:`ismpc_edu.viz.dart_recording.compare_dart_page` supplies both).

    Raises
    ------
    ParameterError
        Before any run, for an unknown scenario or a value out of range.
    """
    if scenario not in SCENARIOS:
        raise ParameterError(f"scenario must be one of {SCENARIOS}, got {scenario!r}")
    check_range("duration", duration, 0.01, 600.0, unit="s")
    runs = {}
    for controller in ("nominal", "robust"):
        cb = (callbacks or {}).get(controller)
        runs[controller] = run_dart_scenario(scenario, controller, gait=gait, robust=robust,
                                             duration=duration, seed=seed, options=options,
                                             progress=progress, callback=cb)
    html = page(runs) if page is not None else ""
    return ComparedRuns(runs["nominal"], runs["robust"], html)
