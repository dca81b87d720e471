"""DART closed loop: the same IS-MPC controller object drives the full-body NAO.

Each control tick ``t_k = k * control_dt`` (100 Hz), in
:meth:`~ismpc_edu.dart.closed_loop.DartClosedLoop.step`:

1. the sensors give the CoM position and velocity and the contact-force ZMP (mean wrench
   over the last tick), with seeded noise (:mod:`ismpc_edu.dart.sensing`), in the frame of
   the support sole (:mod:`ismpc_edu.dart.blind_walker`);
2. the state observer (:class:`~ismpc_edu.sim.state_observer.StateObserver`, a Kalman filter on
   ``(x_c, xdot_c, x_z, w)``) is updated with these measurements and, as a known input,
   the acceleration the LIP leaves out measured on the robot
   (:mod:`ismpc_edu.dart.centroidal`, ``DartOptions.observer_model``): the controller
   never reads the true push or slope;
3. ``w_m^k`` is the observer's estimate (push), the true w (``"oracle"``) or 0 (ramps);
4. IS-MPC (:meth:`~ismpc_edu.core.ismpc.ISMPC.step`) is fed the robot's state
   (``DartOptions.feedback``, default ``"estimate"``: the observer's CoM position and
   velocity, and its own last commanded ZMP);
5. the stabilizer (:mod:`ismpc_edu.dart.stabilizer`) integrates the LIP (9) with ``w_hat``
   over the tick from its CoM reference with IS-MPC's first ZMP velocity and the DCM
   feedback on the ZMP (``DartOptions.wholebody="admittance"``): that CoM is the
   reference of the kinematic controller, and the stance feet get the foot damping and
   force difference offsets from their measured wrenches; the physics runs one tick with
   the pushes (a
   force ``total mass x w`` at a point of :data:`~ismpc_edu.dart.walker.PUSH_POINTS`; the
   paper's 0.71 m/s^2 gives 5.1954 x 0.71 = 3.69 N); ramps are real terrain that the
   walker does not read.

The run stops at a fall (torso tilt above 40 deg or CoM below 0.17 m), recorded as an event
with its time.  The result is the core's :class:`~ismpc_edu.sim.result.SimulationResult`
(``plant="dart"``, CoM / ZMP in the support-sole frame), with the MPC state, the
observer's estimate, the frame pitch, the slope under the CoM and the joint trajectories
in ``extra``.  Measured outcomes of every option: ``robots/README.md``.

Footstep convention: the core's footstep is the centre of the ZMP box and of the sole
rectangle; the sole box of this model is 0.02 m in front of the ankle, so the sole frame
(the ankle projection) is put 0.02 m behind the footstep.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.dart.closed_loop import DartClosedLoop, DartTick, TickCallback
from ismpc_edu.dart.options import DartOptions, check_dart_gait
from ismpc_edu.dart.scene import terrain_from_disturbance, walk_plan_from_footsteps
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.sim.scenarios import Scenario, ScenarioOptions
from ismpc_edu.sim.state_observer import StateObserver

__all__ = ["DartOptions", "simulate_dart", "run_dart_scenario", "walk_plan_from_footsteps",
           "terrain_from_disturbance", "check_dart_gait", "DartClosedLoop", "save_dart_npz",
           "DART_NPZ_KEYS"]

#: Arrays of :func:`save_dart_npz` beyond the core's ``SimulationResult.to_npz``.
DART_NPZ_KEYS = ("slope_under_com", "frame_pitch", "com_world", "mpc_state", "com_ref",
                 "zmp_ref", "force", "com_z")


def _progress(n: int, enabled: bool):
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return None
    return tqdm(total=n, unit="tick", desc="DART", leave=False)


def _run_loop(loop: DartClosedLoop, progress: bool,
              progress_callback: Callable[[int, int], None] | None,
              callback: TickCallback | None) -> SimulationResult:
    bar = _progress(loop.n_ticks, progress)

    def moved(k: int, n: int) -> None:
        if progress_callback is not None:
            progress_callback(k, n)

    def each(lp: DartClosedLoop, tick: DartTick) -> None:
        if bar is not None:
            bar.update(1)
        if callback is not None:
            callback(lp, tick)

    try:
        return loop.run(callback=each, progress=moved)
    finally:
        if bar is not None:
            bar.close()


def simulate_dart(gait: GaitParams, scenario: Scenario, controller: ISMPC, duration: float,
                  options: DartOptions | None = None,
                  observer: StateObserver | None = None, progress: bool = False,
                  label: str = "",
                  progress_callback: Callable[[int, int], None] | None = None,
                  callback: TickCallback | None = None,
                  ) -> SimulationResult:
    """Run the full-body DART closed loop with ``controller`` (see the module docstring):
    a loop over :meth:`DartClosedLoop.step <ismpc_edu.dart.closed_loop.DartClosedLoop.step>`.

    Parameters
    ----------
    gait : GaitParams
        Gait parameters (``com_height`` is the walking height above the terrain).
    scenario : Scenario
        The disturbance (push -> torso force, ramps -> terrain) and the ``w_m`` source.
    controller : ISMPC
        The IS-MPC controller (nominal or robust), with its footstep plan.
    duration : float
        Simulated time, s.
    options : DartOptions, optional
        Physics and loop options.
    observer : StateObserver, optional
        Default: the core's state observer at ``gait.eta`` and ``gait.control_dt``.
    progress : bool
        Show a tqdm progress bar.
    label : str
        Result label.
    progress_callback : callable or None
        Called as ``progress_callback(tick, n_ticks)`` every 25 ticks and at the end (e.g.
        to move a widget's progress bar).
    callback : callable or None
        Called as ``callback(loop, tick)`` after every tick (e.g. a MeshCat recorder,
        :class:`ismpc_edu.viz.dart_recording.DartRecorder`).

    Returns
    -------
    SimulationResult
        Measured CoM / ZMP per tick; ``extra`` has ``fell``, ``fall_time``,
        ``steps_completed``, ``distance_m``, the model trajectory (``com_ref``,
        ``zmp_ref``), and ``q`` / ``dq`` / ``joint_names`` when recorded.
    """
    loop = DartClosedLoop.from_parts(gait, scenario, controller, duration, options=options,
                                     observer=observer, label=label)
    return _run_loop(loop, progress, progress_callback, callback)


def run_dart_scenario(scenario: str = "push", controller: str = "robust",
                      gait: GaitParams | None = None, robust: RobustParams | None = None,
                      duration: float = 10.0, seed: int = 0, solver: str = "daqp",
                      progress: bool = False, options: DartOptions | None = None,
                      plan: FootstepPlan | None = None,
                      progress_callback: Callable[[int, int], None] | None = None,
                      scenario_options: ScenarioOptions | None = None,
                      callback: TickCallback | None = None,
                      ) -> SimulationResult:
    """Run one of the paper's scenarios on the DART NAO with nominal or robust IS-MPC.

    ``gait`` defaults to the ``nao_dart`` preset (walking height 0.26 m); ``robust``
    overrides the scenario's robust parameters; ``scenario_options`` the scenario's own
    knobs (push magnitude, onset and point, ramps; default
    :data:`~ismpc_edu.sim.scenarios.DART_DEFAULTS`).  ``callback(loop, tick)`` is called
    after every tick.  The same as building a
    :class:`~ismpc_edu.dart.closed_loop.DartClosedLoop` with these arguments and running it.
    """
    loop = DartClosedLoop(scenario, controller, gait=gait, robust=robust, duration=duration,
                          seed=seed, solver=solver, options=options, plan=plan,
                          scenario_options=scenario_options)
    return _run_loop(loop, progress, progress_callback, callback)


def save_dart_npz(res: SimulationResult, path: str) -> None:
    """Write a DART run as ``.npz``: the core's arrays (``t``, ``com``, ``zmp``, ``w`` (the
    true disturbance in the LIP sense: push / mass plus ``-g sin(theta)`` of the support
    frame, the sign of the model), ``w_hat``, ``w_m``, ``feasible``, ...) and
    :data:`DART_NPZ_KEYS` (``slope_under_com``: the terrain slope under the CoM, rad,
    signed along x)."""
    arrays = {k: getattr(res, k) for k in (
        "t", "com", "com_velocity", "zmp", "x_u", "zmp_lower", "zmp_upper", "region_lower",
        "region_upper", "w", "w_hat", "w_m", "feasible", "relaxation")}
    arrays.update({k: np.asarray(res.extra[k]) for k in DART_NPZ_KEYS if k in res.extra})
    np.savez_compressed(path, **arrays)
