"""What runs on the Dask workers besides the tasks: a plugin importing the package once."""

from __future__ import annotations

from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin


class ImportPackage(WorkerPlugin):
    """Worker plugin: import the sweep's run code once, when a worker starts (or joins).

    The task functions (:func:`ismpc_edu.sweep.run.run_batch`) are module functions,
    pickled by reference, so a worker imports ``ismpc_edu`` once and keeps it; the plugin
    does it up front so that the first task does not pay for it.
    """

    name = "ismpc_edu-sweep-imports"

    def __init__(self, dart: bool = False) -> None:
        self.dart = dart

    def setup(self, worker: Any) -> None:
        import ismpc_edu.sim.simulate  # noqa: F401
        import ismpc_edu.sweep.run  # noqa: F401

        if self.dart:
            import ismpc_edu.dart.simulate_dart  # noqa: F401
