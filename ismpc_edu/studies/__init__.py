"""Studies built on the loops: ``adversaries`` (class members chosen against the controller),
``adversarial_study`` (Props. 1-2 put to the test over a grid, ``ismpc-edu theorem``),
``paper_check`` (Sect. IV recomputed, ``docs/paper_check.md``), ``experiments`` (the
sweeps and runs behind notebooks 03-06)."""
