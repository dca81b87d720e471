"""Progress of a sweep in a notebook: a bar, the runs done / failed, the rate and ETA.

:func:`ismpc_edu.sweep.run_sweep` shows one by itself in a notebook (``progress=True``);
pass a :class:`SweepProgress` as ``progress=`` to place it yourself. The widget is
updated from the kernel while the sweep runs (ipywidgets sends each change at once).
"""

from __future__ import annotations

import time

import ipywidgets as widgets


class SweepProgress:
    """An ipywidgets progress bar for :func:`~ismpc_edu.sweep.run_sweep`.

    Attributes
    ----------
    bar : IntProgress
        ``value`` runs done (including skipped ones) of ``max`` runs.
    label : HTML
        Runs done, skipped (already in the table), failed, runs/s and the time left.
    widget : HBox
        What to display.
    """

    def __init__(self, description: str = "sweep") -> None:
        self.bar = widgets.IntProgress(value=0, min=0, max=1, description=description,
                                       bar_style="info",
                                       layout=widgets.Layout(width="420px"))
        self.label = widgets.HTML(value="")
        self.widget = widgets.HBox([self.bar, self.label])
        self.total = 0
        self.skipped = 0
        self.done = 0
        self.failed = 0
        self._t0 = time.perf_counter()

    def display(self) -> None:
        """Show the widget in the current output."""
        from IPython.display import display

        display(self.widget)

    def start(self, total: int, skipped: int) -> None:
        self.total, self.skipped, self.done, self.failed = int(total), int(skipped), \
            int(skipped), 0
        self.bar.max = max(self.total, 1)
        self.bar.value = self.done
        self.bar.bar_style = "info"
        self._t0 = time.perf_counter()
        self._render()

    def update(self, done: int, failed: int) -> None:
        self.done, self.failed = int(done), int(failed)
        self.bar.value = self.done
        if self.failed:
            self.bar.bar_style = "warning"
        self._render()

    def close(self) -> None:
        if self.done >= self.total and not self.failed:
            self.bar.bar_style = "success"
        self._render(final=True)

    def _render(self, final: bool = False) -> None:
        wall = time.perf_counter() - self._t0
        ran = self.done - self.skipped
        rate = ran / wall if wall > 0 and ran > 0 else 0.0
        parts = [f"<b>{self.done}/{self.total}</b> runs"]
        if self.skipped:
            parts.append(f"{self.skipped} from the table")
        if self.failed:
            parts.append(f"<span style='color:#b00'>{self.failed} failed</span>")
        if rate > 0:
            parts.append(f"{rate:.1f} runs/s")
            if not final and self.done < self.total:
                parts.append(f"~{(self.total - self.done) / rate:.0f} s left")
        if final:
            parts.append(f"{wall:.1f} s")
        self.label.value = " · ".join(parts)
