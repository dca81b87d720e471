"""Studies built on the loops: ``adversaries`` (class members chosen against the controller),
``adversarial_study`` (Props. 1-2 put to the test over a grid, ``ismpc-edu theorem``),
``paper_check`` (Sect. IV recomputed, ``docs/paper_check.md``), ``lip_runs`` (the
LIP runs and sweeps behind notebooks 03-06: one run with a given r, infeasibility over
(Delta^max, r), the nominal drift)."""
