"""Every benchmark (``ismpc-edu bench``): ``run`` (the entry point: QP solvers, LIP and DART
loops), ``widgets`` (dashboards in the kernel), ``browser`` and ``browser_session``
(dashboards in chromium), ``dart`` and ``dart_widgets`` (the DART loop and dashboards),
``sweep`` (sweep scaling)."""
