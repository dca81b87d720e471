"""DART closed loop: the same IS-MPC controller object drives the full-body NAO.

Each control tick ``t_k = k * control_dt`` (100 Hz), in
:meth:`~ismpc_edu.dart.closed_loop.DartClosedLoop.step`:

1. the sensors give the CoM position and velocity and the contact-force ZMP (mean wrench
   over the last tick), with seeded noise (:mod:`ismpc_edu.dart.sensing`), in the frame of
   the support sole (:mod:`ismpc_edu.dart.blind_walker`);
2. the state observer (:class:`~ismpc_edu.observer.StateObserver`, a Kalman filter on
   ``(x_c, xdot_c, x_z, w)``) is updated with these measurements and, as a known input,
   the acceleration the LIP leaves out measured on the robot
   (:mod:`ismpc_edu.dart.centroidal`, ``DartOptions.observer_model``): the controller
   never reads the true push or slope;
3. ``w_m^k`` is the observer's estimate (push), the true w (``"oracle"``) or 0 (ramps);
4. IS-MPC (:meth:`~ismpc_edu.ismpc.ISMPC.step`) is fed the robot's state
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
with its time.  The result is the core's :class:`~ismpc_edu.result.SimulationResult`
(``plant="dart"``, CoM / ZMP in the support-sole frame), with the MPC state, the
observer's estimate, the frame pitch, the slope under the CoM and the joint trajectories
in ``extra``.  Measured outcomes of every option: ``robots/README.md``.

Footstep convention: the core's footstep is the centre of the ZMP box and of the sole
rectangle; the sole box of this model is 0.02 m in front of the ankle, so the sole frame
(the ankle projection) is put 0.02 m behind the footstep.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ismpc_edu.dart.blind_walker import BlindOptions
from ismpc_edu.dart.closed_loop import DartClosedLoop, DartTick, TickCallback
from ismpc_edu.dart.nao_description import SOLE_OFFSET_X
from ismpc_edu.dart.plan import Footstep as DartFootstep
from ismpc_edu.dart.plan import WalkPlan
from ismpc_edu.dart.sensing import SensorNoise
from ismpc_edu.dart.stabilizer import StabilizerGains
from ismpc_edu.dart.walker import DEFAULT_WALKING_HEIGHT
from ismpc_edu.dart.world import PhysicsOptions
from ismpc_edu.dart.world import RampTerrain as DartRamps
from ismpc_edu.disturbances import Disturbance
from ismpc_edu.disturbances import RampTerrain as LipRamps
from ismpc_edu.exceptions import ParameterError, check_range
from ismpc_edu.footsteps import FootstepPlan
from ismpc_edu.ismpc import ISMPC
from ismpc_edu.observer import StateObserver, StateObserverParams
from ismpc_edu.params import GaitParams, RobustParams
from ismpc_edu.result import SimulationResult
from ismpc_edu.scenarios import MIDRANGE_SOURCES, Scenario, ScenarioOptions

__all__ = ["DartOptions", "simulate_dart", "run_dart_scenario", "walk_plan_from_footsteps",
           "terrain_from_disturbance", "check_dart_gait", "DartClosedLoop", "save_dart_npz",
           "DART_NPZ_KEYS"]

#: Arrays of :func:`save_dart_npz` beyond the core's ``SimulationResult.to_npz``.
DART_NPZ_KEYS = ("slope_under_com", "frame_pitch", "com_world", "mpc_state", "com_ref",
                 "zmp_ref", "force", "com_z")


FEEDBACKS = ("estimate", "blend", "observer", "measured", "model")
WHOLEBODY = ("admittance", "stiff")
OBSERVER_MODELS = ("lip", "whole_body")


@dataclass(frozen=True)
class DartOptions:
    """Options of the DART closed loop.

    Attributes
    ----------
    physics : PhysicsOptions
        Physics time step and collision detector.
    swing_height : float
        Swing-foot apex, m.
    midrange_source : str or None
        ``"observer"``, ``"oracle"`` (the true w) or ``"zero"``; ``None`` takes the
        scenario's (push: observer, ramps: zero).
    feedback : str
        The state IS-MPC is fed at every tick: ``"estimate"`` (default: the CoM position
        and velocity of the :class:`~ismpc_edu.observer.StateObserver`, the ZMP state its
        own last commanded ZMP; the :class:`~ismpc_edu.dart.stabilizer.Stabilizer` keeps the
        CoM reference of the kinematic layer and answers for commanded vs measured ZMP),
        ``"blend"`` (the prediction model's state pulled towards the measured CoM, CoM
        velocity and ZMP with ``blend_gains``, the authors' "quasi-closed loop"),
        ``"observer"`` (the whole observer estimate, its ZMP included), ``"measured"``
        (the noisy measurements themselves) or ``"model"`` (the prediction model's own
        roll-out, the open loop of earlier versions, for comparison only).  Measured
        outcomes of each are in ``robots/README.md``.
    blend_gains : (3,) floats
        Gains on ``(x_c, xdot_c, x_z)`` of ``"blend"``, in [0, 1].
    wholebody : str
        ``"admittance"`` (default): the CoM reference integrates the LIP (9) with the
        observer's ``w_hat``: the whole-body layer lets the CoM yield to the estimated
        external force (a CoM admittance of mass m), so the contact ZMP stays where IS-MPC
        puts it and the disturbance moves the CoM, as on a torque-controlled robot.
        ``"stiff"``: it integrates the prediction model, Eq. (16) with ``w_m`` (robust) or
        Eq. (4) (nominal): the CoM follows the model and a disturbance not in ``w_m``
        only moves the measured ZMP (by ``(w - w_m) / eta^2``).
    sensor_noise : SensorNoise or None
        Measurement noise (default :class:`~ismpc_edu.dart.sensing.SensorNoise`;
        ``SensorNoise.clean()`` for none).
    noise_seed : int or None
        Seed of the noise (None: the scenario seed).
    observer : StateObserverParams or None
        Observer noise intensities (default: :class:`~ismpc_edu.observer.StateObserverParams`).
    observer_model : str
        ``"whole_body"`` (default): the acceleration the LIP leaves out, measured on the
        robot (normal contact force, CoM height, centroidal angular momentum:
        :mod:`ismpc_edu.dart.centroidal`), is a known input of the observer, so ``w_hat``
        estimates the external part (push, slope).  ``"lip"``: the observer's model is
        the LIP (9), so ``w_hat`` estimates all that the LIP does not explain (the swing
        leg's reaction included: about +-0.5 m/s^2 at each step).  Measured outcomes in
        ``robots/README.md`` ("Observer options on the ramps").
    record_joints : bool
        Keep joint positions and velocities in ``result.extra["q"]`` / ``["dq"]``.
    stop_on_fall : bool
        End the run at the first fall event (else go on for the full duration).
    walker : str
        ``"blind"`` (default, :class:`~ismpc_edu.dart.blind_walker.BlindWalker`: plans
        flat, lands by contact, LIP in the support-sole frame) or ``"terrain"`` (the
        earlier :class:`~ismpc_edu.dart.walker.DartWalker`, whose footsteps and CoM height
        follow the terrain: it reads the terrain, for comparison only).
    blind : BlindOptions or None
        Touch-down, compliance and frame settings of the blind walker (default
        :class:`~ismpc_edu.dart.blind_walker.BlindOptions`).
    midrange_rate : float or None
        Largest change of ``w_m`` per control tick, m/s^2 (None: no limit).  With it,
        ``w_m^k = w_m^{k-1} + clip(w_hat^k - w_m^{k-1}, -midrange_rate, midrange_rate)``:
        the mid-range of Eq. (11) then obeys (12) with a known jump bound, which the
        certified configuration (:mod:`ismpc_edu.certification`) counts in its r.
    reference_w : str
        The disturbance the ``"admittance"`` reference integrates: ``"w_hat"`` (default,
        the observer's estimate) or ``"w_m"`` (the mid-range IS-MPC is given, so that the
        model carried to the next tick sees no ``w_hat - w_m``).
    stabilizer : StabilizerGains
        Gains of the stabilizer of ``feedback="estimate"`` (DCM feedback, foot damping,
        foot force difference; :mod:`ismpc_edu.dart.stabilizer`, their derivations and the
        measured choice of the defaults).
    """

    physics: PhysicsOptions = PhysicsOptions()
    swing_height: float = 0.02
    midrange_source: str | None = None
    feedback: str = "estimate"
    blend_gains: tuple[float, float, float] = (0.1, 0.1, 0.1)
    wholebody: str = "admittance"
    sensor_noise: SensorNoise | None = SensorNoise()
    noise_seed: int | None = None
    observer: StateObserverParams | None = None
    observer_model: str = "whole_body"
    record_joints: bool = True
    stop_on_fall: bool = True
    walker: str = "blind"
    blind: BlindOptions | None = None
    midrange_rate: float | None = None
    reference_w: str = "w_hat"
    stabilizer: StabilizerGains = StabilizerGains()

    def __post_init__(self) -> None:
        if self.reference_w not in ("w_hat", "w_m"):
            raise ParameterError(f"reference_w must be 'w_hat' or 'w_m', "
                                 f"got {self.reference_w!r}")
        if self.midrange_rate is not None:
            check_range("midrange_rate", self.midrange_rate, 0.0, 100.0, unit="m/s^2")
        if self.midrange_source is not None and self.midrange_source not in MIDRANGE_SOURCES:
            raise ParameterError(f"midrange_source must be one of {MIDRANGE_SOURCES}, "
                                 f"got {self.midrange_source!r}")
        if self.feedback not in FEEDBACKS:
            raise ParameterError(f"feedback must be one of {FEEDBACKS}, got {self.feedback!r}")
        if self.wholebody not in WHOLEBODY:
            raise ParameterError(f"wholebody must be one of {WHOLEBODY}, "
                                 f"got {self.wholebody!r}")
        if len(self.blend_gains) != 3 or not all(0.0 <= g <= 1.0 for g in self.blend_gains):
            raise ParameterError(f"blend_gains must be 3 numbers in [0, 1], "
                                 f"got {self.blend_gains!r}")
        if self.observer_model not in OBSERVER_MODELS:
            raise ParameterError(f"observer_model must be one of {OBSERVER_MODELS}, "
                                 f"got {self.observer_model!r}")
        if self.walker not in ("blind", "terrain"):
            raise ParameterError(f"walker must be 'blind' or 'terrain', got {self.walker!r}")
        check_range("swing_height", self.swing_height, 0.0, 0.2, unit="m")


def terrain_from_disturbance(disturbance: Disturbance) -> DartRamps | None:
    """The DART ramps of a core :class:`~ismpc_edu.disturbances.RampTerrain` (else None).

    The core's first and last ramps are the flat ground before and after; the ramps in
    between become contiguous sloped boxes.
    """
    if not isinstance(disturbance, LipRamps):
        return None
    edges = np.asarray(disturbance.edges, dtype=float)
    slopes = np.asarray(disturbance.slopes_deg, dtype=float)
    inner = slice(1, len(slopes) - 1) if len(slopes) > 2 else slice(0, len(slopes))
    e = edges[1:-1] if len(slopes) > 2 else edges
    return DartRamps(slopes_deg=tuple(float(s) for s in slopes[inner]),
                     lengths=tuple(float(v) for v in np.diff(e)), x_start=float(e[0]))


def walk_plan_from_footsteps(plan: FootstepPlan, terrain: DartRamps | None = None,
                             swing_height: float = 0.02,
                             sole_offset: float = SOLE_OFFSET_X) -> WalkPlan:
    """The walker's plan for a core :class:`~ismpc_edu.footsteps.FootstepPlan`.

    During the single support on ``s_j`` the foot of ``s_{j+1}`` swings from where it was to
    ``s_{j+1}``; the swing lasts the whole single support.  The last single support (on
    ``s_N``) has no swing.  Sole frames are put ``sole_offset`` behind the footsteps, and take
    the terrain's height and pitch.
    """
    def foot(f, side: str | None = None) -> DartFootstep:
        return DartFootstep(side or f.side, (float(f.x) - sole_offset, float(f.y), 0.0))

    steps, times = [], []
    sups = plan.supports
    for ph in plan.phases:
        if ph.kind != "ss" or ph.support + 1 >= len(sups):
            continue
        nxt = sups[ph.support + 1]
        steps.append(foot(nxt))
        times.append((float(ph.t_start), float(ph.t_end)))
    g = plan.gait
    wp = WalkPlan(foot(plan.initial_left, "L"), foot(plan.initial_right, "R"), tuple(steps),
                  t_start=g.initial_double_support, t_ss=g.single_support,
                  t_ds=g.double_support, swing_height=swing_height, swing_times=tuple(times))
    if terrain is not None:
        wp = wp.on_terrain(terrain)
    return wp


def _progress(n: int, enabled: bool):
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return None
    return tqdm(total=n, unit="tick", desc="DART", leave=False)


def check_dart_gait(gait: GaitParams) -> None:
    """Raise :class:`ParameterError` if the gait's CoM height is out of the model's reach."""
    if gait.com_height > 0.27:
        raise ParameterError(
            f"com_height {gait.com_height} m is not reachable by the NAO model "
            f"(straight legs: 0.278 m); use about {DEFAULT_WALKING_HEIGHT} m")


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
    :data:`~ismpc_edu.scenarios.DART_DEFAULTS`).  ``callback(loop, tick)`` is called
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
