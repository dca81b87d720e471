"""DART closed loop: the same IS-MPC controller object drives the full-body NAO.

Each control tick ``t_k = k * control_dt`` (100 Hz):

1. the robot's sensors give the measured CoM position and velocity and the measured ZMP
   (mean contact wrench over the last tick, :class:`~ismpc_edu.dart.measure.ContactSensor`);
2. the disturbance observer (:class:`~ismpc_edu.observer.DisturbanceObserver`, the core's)
   is updated with these *measurements*: the controller never reads the true push;
3. ``w_m^k`` is taken from the observer, the disturbance's mid-range (oracle) or 0, as the
   scenario says;
4. IS-MPC (:meth:`~ismpc_edu.ismpc.ISMPC.step`) is fed the **model state** ``(x_c, xdot_c,
   x_z)``: as in the paper, the first input ``xdot_z^k`` integrates the prediction model
   (16) with ``w_m^k`` over the tick, and the resulting CoM ``(x_c, xdot_c)(t_{k+1})`` is
   the reference that the kinematic controller tracks
   (:class:`~ismpc_edu.dart.walker.DartWalker`); see ``DartOptions.model_disturbance``;
5. the physics runs one tick: a push is a force ``total mass x w`` applied at the torso's
   CoM (the paper's 0.71 m/s^2 gives 5.1954 x 0.71 = 3.69 N); ramps are real terrain
   (sloped boxes) under the feet, whose footsteps take the terrain's height and pitch.

Why the model and not the measured state: the kinematic controller tracks the CoM
reference to a fraction of a millimetre, so the measured CoM *is* the model CoM; a push or
a slope does not move the CoM, it moves the measured ZMP (by ``w / eta^2``), which only the
observer sees.  The disturbance therefore reaches IS-MPC only through ``w_m``.

The run stops at a fall (torso tilt above 40 deg or CoM below 0.17 m), recorded as an event
with its time.  The result is the core's :class:`~ismpc_edu.result.SimulationResult`
(``plant="dart"``, measured CoM / ZMP), with the model (reference) trajectory, the joint
positions and velocities, and the full-body metrics in ``extra``.

Footstep convention: the core's footstep is the centre of the ZMP box and of the sole
rectangle; the sole box of this model is 0.02 m in front of the ankle, so the sole frame
(the ankle projection) is put 0.02 m behind the footstep.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ismpc_edu.dart.nao_description import SOLE_OFFSET_X
from ismpc_edu.dart.plan import Footstep as DartFootstep
from ismpc_edu.dart.plan import WalkPlan
from ismpc_edu.dart.walker import DEFAULT_WALKING_HEIGHT, DartWalker
from ismpc_edu.dart.world import PhysicsOptions
from ismpc_edu.dart.world import RampTerrain as DartRamps
from ismpc_edu.disturbances import Disturbance
from ismpc_edu.disturbances import RampTerrain as LipRamps
from ismpc_edu.exceptions import ParameterError, check_range
from ismpc_edu.footsteps import FootstepPlan
from ismpc_edu.ismpc import ISMPC
from ismpc_edu.observer import DisturbanceObserver, ObserverParams
from ismpc_edu.params import GaitParams, RobustParams
from ismpc_edu.result import SERIES, SimulationResult, fill_derived_series, record_tick
from ismpc_edu.scenarios import (
    CONTROLLERS,
    MIDRANGE_SOURCES,
    Scenario,
    ScenarioOptions,
    make_scenario,
)

__all__ = ["DartOptions", "simulate_dart", "run_dart_scenario", "walk_plan_from_footsteps",
           "terrain_from_disturbance"]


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
        ``"observer"``, ``"oracle"`` or ``"zero"``; ``None`` takes the scenario's.
    observer : ObserverParams or None
        Observer noise intensities (default: the core's defaults).
    record_joints : bool
        Keep joint positions and velocities in ``result.extra["q"]`` / ``["dq"]``.
    stop_on_fall : bool
        End the run at the first fall event (else go on for the full duration).
    model_disturbance : str
        How the prediction model that makes the CoM reference is integrated.
        ``"estimate"`` (default): Eq. (16) with the scenario's ``w_m`` for both controllers;
        nominal and robust IS-MPC then differ only by their constraints ((7)/(5) vs
        (15)/(18)), the paper's definition of nominal IS-MPC.  ``"controller"``: as
        :meth:`~ismpc_edu.ismpc.ISMPC.integrate_model` does, Eq. (16) for robust and Eq. (4)
        (no disturbance) for nominal IS-MPC, whose model then never feels the push.
        ``"observer"``: Eq. (16) with the observer's estimate for both controllers even
        when w_m = 0 (ramps): the model then feels the slope as the robot does. Measured
        (10 s ramps, seed 0): nominal 378 infeasible QPs, falls at 8.03 s; robust 845,
        falls at 8.45 s; with the default both walk 18 steps.
    record_every : int
        Record a MeshCat frame every ``record_every`` ticks (0: no recording); the
        :class:`~ismpc_edu.viz.recording.RecordedRun` lands in ``result.extra["recording"]``.
    record_rgba : (4,) floats or None
        Colour of the recorded robot (None: the model's own colours).
    """

    physics: PhysicsOptions = PhysicsOptions()
    swing_height: float = 0.02
    midrange_source: str | None = None
    observer: ObserverParams | None = None
    record_joints: bool = True
    stop_on_fall: bool = True
    model_disturbance: str = "estimate"
    record_every: int = 0
    record_rgba: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.midrange_source is not None and self.midrange_source not in MIDRANGE_SOURCES:
            raise ParameterError(f"midrange_source must be one of {MIDRANGE_SOURCES}")
        if self.model_disturbance not in ("controller", "estimate", "observer"):
            raise ParameterError(
                "model_disturbance must be 'controller', 'estimate' or 'observer'")
        if isinstance(self.record_every, bool) or not isinstance(self.record_every, int) \
                or self.record_every < 0:
            raise ParameterError(
                f"record_every must be an integer >= 0, got {self.record_every!r}")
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


def simulate_dart(gait: GaitParams, scenario: Scenario, controller: ISMPC, duration: float,
                  options: DartOptions | None = None,
                  observer: DisturbanceObserver | None = None, progress: bool = False,
                  label: str = "",
                  progress_callback: Callable[[int, int], None] | None = None,
                  ) -> SimulationResult:
    """Run the full-body DART closed loop with ``controller`` (see the module docstring).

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
    observer : DisturbanceObserver, optional
        Default: the core's observer at ``gait.eta`` and ``gait.control_dt``.
    progress : bool
        Show a tqdm progress bar.
    label : str
        Result label.
    progress_callback : callable or None
        Called as ``progress_callback(tick, n_ticks)`` every 25 ticks and at the end (e.g.
        to move a widget's progress bar).

    Returns
    -------
    SimulationResult
        Measured CoM / ZMP per tick; ``extra`` has ``fell``, ``fall_time``,
        ``steps_completed``, ``distance_m``, the model trajectory (``com_ref``,
        ``zmp_ref``), and ``q`` / ``dq`` / ``joint_names`` when recorded.
    """
    opt = options or DartOptions()
    dt = gait.control_dt
    n = int(round(duration / dt))
    disturbance = scenario.disturbance
    terrain = terrain_from_disturbance(disturbance)
    plan = controller.plan
    wplan = walk_plan_from_footsteps(plan, terrain, opt.swing_height)
    walker = DartWalker(wplan, walking_height=gait.com_height, terrain=terrain,
                        physics=opt.physics, control_dt=dt, com_x_offset=SOLE_OFFSET_X)
    mass = walker.total_mass
    obs = observer or DisturbanceObserver(gait.eta, dt, opt.observer or ObserverParams())
    source = opt.midrange_source or scenario.midrange_source
    eta = gait.eta
    c0 = plan.zmp_centre(0.0)
    state = np.array([c0, [0.0, 0.0], c0])
    com_meas = np.array(walker.skel.getCOM())
    vel_meas = np.zeros(3)
    zmp_meas = np.array([c0[0], c0[1], 0.0])
    keys = (*SERIES, "com_ref", "zmp_ref")
    rec = {k: np.full((n, 2), np.nan) for k in keys}
    com_z = np.full(n, np.nan)
    feas = np.ones((n, 2), dtype=bool)
    ndof = walker.skel.getNumDofs()
    q_rec = np.full((n, ndof), np.nan) if opt.record_joints else None
    dq_rec = np.full((n, ndof), np.nan) if opt.record_joints else None
    threshold = gait.divergence_threshold
    diverged_at = None
    fall = None
    other_events: list[dict] = []
    controller.reset()
    recorder = None
    if opt.record_every > 0:
        from ..viz.recording import RunRecorder

        recorder = RunRecorder(walker.skel, name="robot", every=opt.record_every,
                               rgba=opt.record_rgba)
    bar = _progress(n, progress)
    wall0 = time.perf_counter()
    last = n
    for k in range(n):
        t = k * dt
        w_true = disturbance.value(t, com_meas[:2])
        w_hat = obs.update(com_meas[:2], vel_meas[:2], zmp_meas[:2])
        if source == "observer":
            w_m = w_hat
        elif source == "oracle":
            w_m = disturbance.midrange(t, com_meas[:2])
        else:
            w_m = np.zeros(2)
        out = controller.step(t, state, w_m)
        if opt.model_disturbance == "estimate":
            nxt = controller.model.step(state, out.zmp_velocity, np.asarray(w_m, dtype=float))
        elif opt.model_disturbance == "observer":
            nxt = controller.model.step(state, out.zmp_velocity, w_hat)
        else:
            nxt = controller.integrate_model(state, out.zmp_velocity, w_m)
        force = None
        if terrain is None and np.any(w_true != 0.0):
            force = np.array([mass * w_true[0], mass * w_true[1], 0.0])
        hz = out.horizon
        record_tick(rec, k, com_meas[:2], vel_meas[:2], zmp_meas[:2], out, w_true, w_hat, w_m)
        rec["com_ref"][k] = state[0]
        rec["zmp_ref"][k] = state[2]
        com_z[k] = com_meas[2]
        feas[k] = out.feasible
        if q_rec is not None:
            q_rec[k] = walker.skel.getPositions()
            dq_rec[k] = walker.skel.getVelocities()
        if recorder is not None:
            _record_frame(recorder, t, walker, com_meas, zmp_meas, hz, gait, force)
        tick = walker.tick(nxt[0], nxt[1], external_force=force)
        state = nxt
        com_meas, vel_meas = tick.com, tick.com_velocity
        if tick.zmp is not None:
            zmp_meas = tick.zmp
        # |x_u - x_z| of the recorded tick, Eq. (2)
        div = float(np.max(np.abs(rec["com"][k] + rec["com_velocity"][k] / eta
                                  - rec["zmp"][k])))
        if diverged_at is None and div > threshold:
            diverged_at = t
        if bar is not None:
            bar.update(1)
        if progress_callback is not None and k % 25 == 0:
            progress_callback(k, n)
        if tick.fell and fall is None:
            fall = tick.fall
            other_events.append({"type": "fall", "t": round(float(fall.time), 6),
                                 "reason": fall.reason,
                                 "tilt_deg": float(np.degrees(fall.tilt)),
                                 "com_height": fall.com_height})
            if opt.stop_on_fall:
                last = k + 1
                break
    wall = time.perf_counter() - wall0
    if bar is not None:
        bar.close()
    if progress_callback is not None:
        progress_callback(n, n)
    sl = slice(0, last)
    t_arr = dt * np.arange(n)[sl]
    fill_derived_series(rec, eta, plan, gait.zmp_box, t_arr)
    end = fall.time if fall is not None else walker.time
    steps_done = int(np.sum(wplan.times[:, 1] <= end + 1e-9)) if len(wplan.steps) else 0
    extra = {
        "fell": fall is not None,
        "fall_time": None if fall is None else round(float(fall.time), 6),
        "steps_completed": steps_done,
        "distance_m": float(com_meas[0] - rec["com"][0, 0]),
        "push_start": scenario.push_start,
        "push_force_n": (float(mass * np.max(np.abs(disturbance.value(1e9))))
                         if terrain is None else 0.0),
        "total_mass_kg": mass,
        "walking_height_m": gait.com_height,
        "physics_dt": opt.physics.time_step,
        "collision_detector": opt.physics.collision_detector,
        "midrange_source": source,
        "model_disturbance": opt.model_disturbance,
        "com_ref": rec["com_ref"][sl],
        "zmp_ref": rec["zmp_ref"][sl],
        "com_z": com_z[sl],
    }
    if recorder is not None:
        extra["recording"] = recorder.finish(
            footsteps=_footstep_rects(plan, gait, terrain),
            terrain=_terrain_boxes(terrain), label=label or "run")
    if q_rec is not None:
        extra.update(q=q_rec[sl], dq=dq_rec[sl],
                     joint_names=[walker.skel.getDof(i).getName() for i in range(ndof)])
    keep = ("com_ref", "zmp_ref")
    return SimulationResult(
        label=label or ("robust" if controller.is_robust else "nominal"),
        plant="dart", gait=gait, plan=plan, t=t_arr, feasible=feas[sl],
        events=list(controller.events), other_events=other_events, wall_s=wall,
        diverged_at=diverged_at, extra=extra,
        **{k: v[sl] for k, v in rec.items() if k not in keep},
    )


def run_dart_scenario(scenario: str = "push", controller: str = "robust",
                      gait: GaitParams | None = None, robust: RobustParams | None = None,
                      duration: float = 10.0, seed: int = 0, solver: str = "daqp",
                      progress: bool = False, options: DartOptions | None = None,
                      plan: FootstepPlan | None = None,
                      progress_callback: Callable[[int, int], None] | None = None,
                      scenario_options: ScenarioOptions | None = None,
                      ) -> SimulationResult:
    """Run one of the paper's scenarios on the DART NAO with nominal or robust IS-MPC.

    ``gait`` defaults to the ``nao_dart`` preset (walking height 0.26 m); ``robust``
    overrides the scenario's robust parameters; ``scenario_options`` the scenario's own
    knobs (push magnitude and onset, ramp slopes).
    """
    from ismpc_edu.params import preset

    if controller not in CONTROLLERS:
        raise ParameterError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    gait = gait or preset("nao_dart")
    if gait.com_height > 0.27:
        raise ParameterError(
            f"com_height {gait.com_height} m is not reachable by the NAO model "
            f"(straight legs: 0.278 m); use about {DEFAULT_WALKING_HEIGHT} m")
    sc = make_scenario(scenario, gait, seed=seed, duration=duration, options=scenario_options)
    rp = robust or sc.robust
    plan = plan or FootstepPlan.generate(gait)
    ctrl = ISMPC(gait, plan, rp if controller == "robust" else None, solver=solver)
    res = simulate_dart(gait, sc, ctrl, duration, options=options, progress=progress,
                        label=f"{controller} / {scenario} (DART)",
                        progress_callback=progress_callback)
    res.extra.update({
        "scenario": scenario, "controller": controller,
        "delta_max": rp.delta_max if controller == "robust" else 0.0,
        "restriction": ctrl.restriction.name,
        "r": getattr(ctrl.restriction, "r", None),
        "disturbance": sc.disturbance.label,
    })
    return res


def _record_frame(recorder, t: float, walker, com, zmp, hz, gait: GaitParams, force) -> None:
    """One MeshCat frame: robot, CoM, measured ZMP, the current ZMP box and the restricted
    box at the middle of the control horizon, and the push arrow."""
    from ..viz.meshcat_overlays import Rect

    c0 = 0.5 * (hz.nominal_lower + hz.nominal_upper)
    i = hz.lower.shape[0] // 2
    lo, hi = hz.lower[i], hz.upper[i]
    restricted = None
    if np.all(hi > lo):
        mid = 0.5 * (lo + hi)
        restricted = Rect(float(mid[0]), float(mid[1]), float(hi[0] - lo[0]),
                          float(hi[1] - lo[1]))
    zmp3 = np.array([zmp[0], zmp[1], zmp[2] if len(zmp) > 2 else 0.0])
    recorder.record(
        t, walker.skel, com=np.asarray(com, dtype=float)[:3], zmp=zmp3,
        zmp_bounds=Rect(float(c0[0]), float(c0[1]), gait.zmp_box, gait.zmp_box,
                        z=float(zmp3[2])),
        zmp_restricted=restricted,
        push_point=np.asarray(com, dtype=float)[:3] if force is not None else None,
        push_force=force if force is not None else np.zeros(3),
    )


def _footstep_rects(plan: FootstepPlan, gait: GaitParams, terrain) -> list:
    from ..viz.meshcat_overlays import Rect

    feet = [plan.initial_left, plan.initial_right, *plan.supports]
    z = (lambda x: float(terrain.height(x))) if terrain is not None else (lambda x: 0.0)
    return [Rect(f.x, f.y, gait.zmp_box, gait.zmp_box, z=z(f.x)) for f in feet]


def _terrain_boxes(terrain) -> list:
    if terrain is None:
        return []
    from ..viz.meshcat_overlays import TerrainBox

    k = terrain.knots
    boxes = []
    for (x0, z0), (x1, z1) in zip(k[:-1], k[1:], strict=True):
        length = float(np.hypot(x1 - x0, z1 - z0))
        slope = float(np.degrees(np.arctan2(z1 - z0, x1 - x0)))
        boxes.append(TerrainBox.ramp(float(x0), length, 0.4, slope, z_start=float(z0)))
    return boxes
