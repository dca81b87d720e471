"""The paper's math, and nothing else (numpy, scipy and daqp only).

Read in this order:

======================  =================================================================
module                  what (equations of the paper)
======================  =================================================================
``params``              :class:`GaitParams`, :class:`RobustParams`, presets (Sect. IV)
``lip``                 the LIP (1), x_u / x_s (2)-(3), x_u dynamics (10), exact discretisation
``footsteps``           the footstep plan, timing, the ZMP box (5), the anticipative tail
``restriction``         R(t): linear (19), saturated, exponential; conditions (17), (20)
``disturbances``        the class (11)-(12), its random members, the membership check
``qp``                  the QP data at t_k: constraints (7)/(15) and (5)/(18)
``feasibility``         the region (8)/(21), the bounds of Props. 1-2 (22)-(23), mu^max
``solvers``             QP backends: DAQP (the cvxpy reference is in ``sim.reference_qp``)
``ismpc``               :class:`ISMPC`: one step = the QP of each axis, solved or the fallback
``observer``            the disturbance observer that estimates w (the role of [34])
``exceptions``          :class:`ParameterError`, :class:`MissingExtraError`
======================  =================================================================
"""
