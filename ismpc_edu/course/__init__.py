"""The course around the notebooks: ``exercises`` (checkers, the graded assignment; the
solutions are outside the package, in the repository's ``course/solutions/``),
``course_map`` (notebook 00's map), ``site`` and ``site_math`` (the static site)."""
