"""The DART closed loop as a steppable object: one control tick per :meth:`DartClosedLoop.step`.

API (stable)
------------
::

    loop = DartClosedLoop("push", "robust", duration=10.0)     # same arguments as
                                                                # run_dart_scenario
    while not loop.done:
        tick = loop.step()                  # one 100 Hz control tick -> DartTick
        if tick.t > 3.0 and not pushed:
            loop.apply_push((0.0, 4.0, 0.0), 0.2, point="torso_com")   # an extra user push
    res = loop.result()                     # SimulationResult (plant="dart")

    loop.run(callback=lambda loop, tick: ...)   # or all remaining ticks, with a per-tick
                                                # callback (recording, widgets, progress)

* ``DartClosedLoop(scenario, controller, gait, robust, duration, seed, solver, options,
  plan, scenario_options, label)``: the arguments of
  :func:`~ismpc_edu.dart.simulate_dart.run_dart_scenario`;
  :meth:`DartClosedLoop.from_parts` builds one from a gait, a
  :class:`~ismpc_edu.sim.scenarios.Scenario` and an :class:`~ismpc_edu.core.ismpc.ISMPC` (what
  :func:`~ismpc_edu.dart.simulate_dart.simulate_dart` does).
* :meth:`DartClosedLoop.step` runs one control tick and returns a :class:`DartTick`
  (what the robot's sensors gave, the state IS-MPC was fed, ``w``/``w_hat``/``w_m``, the
  forces applied, the controller output).  After the end (``done``) it raises
  :class:`~ismpc_edu.core.exceptions.ParameterError`.
* :meth:`DartClosedLoop.apply_push` adds a push (N, world frame) from now for
  ``duration_s`` seconds at ``point`` (:data:`PUSH_POINTS`): the force is what DART
  applies; the controller is never told.
* :attr:`DartClosedLoop.done`: the duration is over, or the robot fell (with
  ``stop_on_fall``).
* :meth:`DartClosedLoop.result` -> :class:`~ismpc_edu.sim.result.SimulationResult` of the ticks
  run so far (callable at any time).
* Read-only for views: ``loop.walker`` (``loop.walker.skel`` is the DART skeleton),
  ``loop.gait``, ``loop.plan``, ``loop.terrain``, ``loop.t``, ``loop.k``, ``loop.n_ticks``.

``dart/`` imports nothing from ``viz/``: MeshCat recording is a per-tick callback
(:class:`ismpc_edu.viz.dart_recording.DartRecorder`).

What one tick does is described in :mod:`ismpc_edu.dart.simulate_dart`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC, StepOutput
from ismpc_edu.core.observer import StateObserver, StateObserverParams
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.dart.blind_walker import BlindWalker
from ismpc_edu.dart.centroidal import MomentumSensor, lip_residual
from ismpc_edu.dart.infeasibility import diagnose
from ismpc_edu.dart.nao_description import SOLE_OFFSET_X
from ismpc_edu.dart.options import DartOptions, check_dart_gait
from ismpc_edu.dart.scene import terrain_from_disturbance, walk_plan_from_footsteps
from ismpc_edu.dart.sensing import NoisySensors, SensorNoise
from ismpc_edu.dart.stabilizer import Stabilizer, foot_wrenches, polygon_distance, sole_corners
from ismpc_edu.dart.walker import PUSH_POINTS, DartWalker
from ismpc_edu.sim.result import SERIES, SimulationResult, fill_derived_series, record_tick
from ismpc_edu.sim.scenarios import (
    CONTROLLERS,
    DART_DEFAULTS,
    Scenario,
    ScenarioOptions,
    make_scenario,
)

__all__ = ["DartTick", "DartClosedLoop", "PUSH_POINTS", "TickCallback"]

#: a contact ZMP farther than this outside the support polygon counts as outside, m
#: (the centre of pressure of unilateral contacts lies in the hull of the contact points:
#: an exact-arithmetic ZMP on an edge the foot rocks about comes out ~1e-7 m off it)
POLYGON_TOLERANCE = 1e-5
#: a contact ZMP closer than this to the polygon's edge counts as "at the edge", m (the
#: sole is rocking about that edge, or about to)
EDGE_MARGIN = 1e-3


@dataclass(frozen=True)
class DartTick:
    """One control tick of the DART closed loop (world frame unless said).

    Attributes
    ----------
    k : int
        Tick index; the tick ran over ``[t, t + control_dt)``.
    t : float
        Time ``t_k`` at which IS-MPC was stepped, s.
    com, com_velocity : (3,) ndarray
        CoM position and velocity the robot's sensors gave at ``t_k`` (noisy when the
        sensors are).
    zmp : (3,) ndarray
        Measured ZMP at ``t_k`` (mean contact wrench over the previous tick).
    state : (3, 2) ndarray
        ``(x_c, xdot_c, x_z)`` x (x, y) that IS-MPC was fed.
    w, w_hat, w_m : (2,) ndarray
        True disturbance (LIP sense, Eq. (9)), the observer's estimate, the mid-range
        given to IS-MPC.
    feasible : (2,) bool ndarray
        QP feasible as posed, per axis.
    force : (3,) ndarray
        Total external force applied during the tick (scenario push plus user pushes), N.
    pushes : tuple of (force (3,), point str)
        The individual pushes applied during the tick.
    output : StepOutput
        IS-MPC's output (ZMP velocity, horizon data, region).
    fell : bool
        A fall was detected at the end of the tick.
    """

    k: int
    t: float
    com: np.ndarray
    com_velocity: np.ndarray
    zmp: np.ndarray
    state: np.ndarray
    w: np.ndarray
    w_hat: np.ndarray
    w_m: np.ndarray
    feasible: np.ndarray
    force: np.ndarray
    pushes: tuple
    output: StepOutput = field(repr=False)
    fell: bool = False


#: ``callback(loop, tick)`` called after every tick by :meth:`DartClosedLoop.run`.
TickCallback = Callable[["DartClosedLoop", DartTick], None]


@dataclass
class _UserPush:
    force: np.ndarray
    t_start: float
    t_end: float
    point: str


class DartClosedLoop:
    """IS-MPC closed on the full-body NAO in DART, one control tick at a time.

    Parameters are those of :func:`~ismpc_edu.dart.simulate_dart.run_dart_scenario`
    (see the module docstring for the API).
    """

    def __init__(self, scenario: str = "push", controller: str = "robust",
                 gait: GaitParams | None = None, robust: RobustParams | None = None,
                 duration: float = 10.0, seed: int = 0, solver: str = "daqp",
                 options=None, plan: FootstepPlan | None = None,
                 scenario_options: ScenarioOptions | None = None, label: str = "") -> None:
        from ismpc_edu.core.params import preset

        if controller not in CONTROLLERS:
            raise ParameterError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
        gait = gait or preset("nao_dart")
        check_dart_gait(gait)
        sc = make_scenario(scenario, gait, seed=seed, duration=duration,
                           options=scenario_options or DART_DEFAULTS)
        rp = robust or sc.robust
        plan = plan or FootstepPlan.generate(gait)
        ctrl = ISMPC(gait, plan, rp if controller == "robust" else None, solver=solver)
        self._setup(gait, sc, ctrl, duration, options, None,
                    label or f"{controller} / {scenario} (DART)", seed=seed)
        self.extra.update({
            "scenario": scenario, "controller": controller,
            "delta_max": rp.delta_max if controller == "robust" else 0.0,
            "restriction": ctrl.restriction.name,
            "r": getattr(ctrl.restriction, "r", None),
            "disturbance": sc.disturbance.label, "seed": int(seed),
        })

    @classmethod
    def from_parts(cls, gait: GaitParams, scenario: Scenario, controller: ISMPC,
                   duration: float, options=None, observer: StateObserver | None = None,
                   label: str = "") -> DartClosedLoop:
        """A loop from a gait, a built :class:`~ismpc_edu.sim.scenarios.Scenario` and a built
        :class:`~ismpc_edu.core.ismpc.ISMPC` (and optionally the observer)."""
        self = cls.__new__(cls)
        self._setup(gait, scenario, controller, duration, options, observer,
                    label or ("robust" if controller.is_robust else "nominal"))
        return self

    # ------------------------------------------------------------------ set-up
    def _setup(self, gait: GaitParams, scenario: Scenario, controller: ISMPC,
               duration: float, options, observer: StateObserver | None,
               label: str, seed: int = 0) -> None:
        if not (duration > 0.0 and np.isfinite(duration)):
            raise ParameterError(f"duration must be a positive number of seconds, "
                                 f"got {duration!r}")
        opt = options or DartOptions()
        self.options = opt
        self.gait, self.scenario, self.controller = gait, scenario, controller
        self.label = label
        self.dt = gait.control_dt
        self.n_ticks = int(round(duration / self.dt))
        self.disturbance = scenario.disturbance
        self.terrain = terrain_from_disturbance(self.disturbance)
        self.plan = controller.plan
        kw = dict(walking_height=gait.com_height, terrain=self.terrain, physics=opt.physics,
                  control_dt=self.dt, com_x_offset=SOLE_OFFSET_X,
                  push_point=scenario.push_point)
        if opt.walker == "blind":
            # the walker plans flat: the terrain only builds the world (and the referee)
            self.walk_plan = walk_plan_from_footsteps(self.plan, None, opt.swing_height)
            self.walker = BlindWalker(self.walk_plan, blind=opt.blind, **kw)
        else:  # "terrain": footsteps and CoM height follow the terrain (earlier walker)
            self.walk_plan = walk_plan_from_footsteps(self.plan, self.terrain,
                                                      opt.swing_height)
            self.walker = DartWalker(self.walk_plan, **kw)
        self.mass = self.walker.total_mass
        self.observer = observer or StateObserver(gait.eta, self.dt,
                                                  opt.observer or StateObserverParams())
        noise = opt.sensor_noise if opt.sensor_noise is not None else SensorNoise.clean()
        self.sensors = NoisySensors(noise, seed=opt.noise_seed if opt.noise_seed is not None
                                    else seed)
        self.source = opt.midrange_source or scenario.midrange_source
        # observer_model="whole_body": the measured acceleration the LIP leaves out
        self._momentum = (MomentumSensor(self.walker.skel)
                          if opt.observer_model == "whole_body" else None)
        self._lip_input: tuple[float, np.ndarray] | None = None
        self._momentum_prev = (self._momentum.angular_momentum()
                               if self._momentum is not None else None)
        self._zdot = np.zeros(2)
        c0 = self.plan.zmp_centre(0.0)
        self._state = np.array([c0, [0.0, 0.0], c0])
        # feedback="estimate": the stabilizer between IS-MPC and the kinematic layer
        self.stabilizer = None
        if opt.feedback == "estimate":
            self.stabilizer = Stabilizer(opt.stabilizer, controller.model, gait.eta, self.dt)
            self.stabilizer.reset(c0, (0.0, 0.0))
            g = opt.stabilizer
            if g.cop_admittance > 0.0 or g.force_admittance > 0.0:  # the feet are moved
                self.walker.foot_offsets = self.stabilizer.feet
        self._soles = {"L": self.walker.skel.getBodyNode("l_sole"),
                       "R": self.walker.skel.getBodyNode("r_sole")}
        self._cop_rng = np.random.default_rng(
            [opt.noise_seed if opt.noise_seed is not None else seed, 2])
        self._com = self.walker.frame.to_plan(self.walker.skel.getCOM())
        self._vel = np.zeros(3)
        self._com_world = np.array(self.walker.skel.getCOM())
        self._zmp = np.array([c0[0], c0[1], 0.0])
        n = self.n_ticks
        self._rec = {k: np.full((n, 2), np.nan) for k in (*SERIES, "com_ref", "zmp_ref")}
        self._mpc_state = np.full((n, 3, 2), np.nan)
        self._next_state = np.full((n, 3, 2), np.nan)
        self._model_next = np.full((n, 3, 2), np.nan)
        self._frame_origin = np.full((n, 3), np.nan)
        self._estimate = np.full((n, 4, 2), np.nan)
        self._com_z = np.full(n, np.nan)
        self._com_world_rec = np.full((n, 3), np.nan)
        self._pitch = np.full(n, np.nan)
        self._feas = np.ones((n, 2), dtype=bool)
        self._force = np.zeros((n, 3))
        self._zmp_margin = np.full(n, np.nan)  # contact ZMP to the support polygon's edge
        self._zmp_desired = np.full((n, 2), np.nan)
        # the QP's restricted ZMP bounds (18) on its last control sample, t_k + C delta
        self._qp_end_lower = np.full((n, 2), np.nan)
        self._qp_end_upper = np.full((n, 2), np.nan)
        ndof = self.walker.skel.getNumDofs()
        self._q = np.full((n, ndof), np.nan) if opt.record_joints else None
        self._dq = np.full((n, ndof), np.nan) if opt.record_joints else None
        self._user_pushes: list[_UserPush] = []
        self._fall = None
        self._diverged_at: float | None = None
        self._other_events: list[dict] = []
        self._wall = 0.0
        self.k = 0
        self._stopped = False
        controller.reset()
        self.extra: dict = {}

    # ------------------------------------------------------------------ properties
    @property
    def t(self) -> float:
        """Time of the next tick, s."""
        return self.k * self.dt

    @property
    def done(self) -> bool:
        """The duration is over, or the robot fell and ``stop_on_fall`` is set."""
        return self._stopped or self.k >= self.n_ticks

    @property
    def fell(self) -> bool:
        """A fall has been detected."""
        return self._fall is not None

    # ------------------------------------------------------------------ pushes
    def apply_push(self, force_xyz_newton, duration_s: float, point: str = "com") -> None:
        """Push the robot with ``force_xyz_newton`` (N, world frame) from the next tick on
        for ``duration_s`` seconds, at ``point`` (one of :data:`PUSH_POINTS`).

        The controller is not told: only the sensors (and the observer) see the push.
        """
        if self.done:
            raise ParameterError(f"apply_push: the loop is done (t = {self.t:g} s, "
                                 f"{self.n_ticks} ticks run); a push now would never "
                                 f"act: push before the last tick")
        try:
            raw = np.asarray(force_xyz_newton, dtype=object).reshape(-1)
            if any(isinstance(x, (str, bytes)) for x in raw):  # numbers, not their text
                raise TypeError
            f = np.asarray(force_xyz_newton, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ParameterError(f"force_xyz_newton must be 3 finite numbers within "
                                 f"[-200, 200] N, got {force_xyz_newton!r}") from None
        if f.shape != (3,) or not np.all(np.isfinite(f)) or np.max(np.abs(f)) > 200.0:
            raise ParameterError(f"force_xyz_newton must be 3 finite numbers within "
                                 f"[-200, 200] N, got {f.tolist()}")
        if not (isinstance(duration_s, (int, float)) and 0.0 < duration_s <= 600.0):
            raise ParameterError(f"duration_s must be in (0, 600] s, got {duration_s!r}")
        if point not in PUSH_POINTS:
            raise ParameterError(f"point must be one of {PUSH_POINTS}, got {point!r}")
        t0 = self.t
        self._user_pushes.append(_UserPush(f, t0, t0 + float(duration_s), point))

    def _pushes_at(self, t: float, w_true: np.ndarray) -> list[tuple[np.ndarray, str]]:
        pushes = []
        if self.terrain is None and (w_true[0] != 0.0 or w_true[1] != 0.0):
            pushes.append((np.array([self.mass * w_true[0], self.mass * w_true[1], 0.0]),
                           self.scenario.push_point))
        for p in self._user_pushes:
            if p.t_start - 1e-9 <= t < p.t_end - 1e-9:
                pushes.append((p.force, p.point))
        return pushes

    # ------------------------------------------------------------------ one tick
    def step(self) -> DartTick:
        """Run one control tick (see :mod:`ismpc_edu.dart.simulate_dart`)."""
        if self.done:
            raise ParameterError("the closed loop is done (duration over or fallen): "
                                 "build a new DartClosedLoop")
        wall0 = time.perf_counter()
        k, t = self.k, self.t
        opt, rec = self.options, self._rec
        com, vel, zmp = self._com, self._vel, self._zmp
        w_scenario = self.disturbance.value(t, com[:2])
        pushes = self._pushes_at(t, w_scenario)
        force = np.zeros(3)
        for f, _ in pushes:
            force += f
        # the true disturbance in the LIP sense (Eq. (9)) in the controller's frame: the
        # pushes / mass plus gravity along the support sole, -g sin(theta)
        pitch = self.walker.frame.pitch
        w_true = force[:2] / self.mass + np.array(
            [-self.walker.physics.gravity * np.sin(pitch), 0.0])
        self._pitch[k] = pitch
        self._com_world_rec[k] = self._com_world
        # what the sensors give (noisy), and the observer's estimate from it
        com_m, vel_m, zmp_m = self.sensors.measure(com, vel, zmp)
        residual = None
        if self._lip_input is not None:  # over the last tick (centroidal.lip_residual)
            residual = lip_residual(com_m, zmp_m, self._lip_input[0], self._lip_input[1],
                                    self.mass, self.gait.eta)
        est = self.observer.update(com_m[:2], vel_m[:2], zmp_m[:2], self._zdot,
                                   acceleration=residual)
        w_hat = est[3].copy()
        if self.source == "observer":
            w_m = w_hat
            if opt.midrange_rate is not None and k > 0:  # Eq. (12) with a known jump
                last = self._rec["w_m"][k - 1]
                w_m = last + np.clip(w_hat - last, -opt.midrange_rate, opt.midrange_rate)
        elif self.source == "oracle":
            w_m = w_true.copy()
        else:
            w_m = np.zeros(2)
        state = self._feedback_state(est, com_m, vel_m, zmp_m)
        out = self.controller.step(t, state, w_m)
        nxt = self._reference(state, out, w_m, w_hat, zmp_m[:2])
        self._zdot = out.zmp_velocity
        self._mpc_state[k] = state
        # the prediction model's own successor, Eq. (16) (for the infeasibility diagnosis)
        self._model_next[k] = self.controller.integrate_model(state, out.zmp_velocity, w_m)
        self._estimate[k] = est
        record_tick(rec, k, com[:2], vel[:2], zmp[:2], out, w_true, w_hat, w_m)
        rec["com_ref"][k] = state[0]
        rec["zmp_ref"][k] = state[2]
        self._com_z[k] = com[2]
        self._feas[k] = out.feasible
        self._qp_end_lower[k] = out.horizon.lower[-1]
        self._qp_end_upper[k] = out.horizon.upper[-1]
        self._force[k] = force
        if self._q is not None:
            self._q[k] = self.walker.skel.getPositions()
            self._dq[k] = self.walker.skel.getVelocities()
        if self.stabilizer is not None:
            self._zmp_desired[k] = self.stabilizer.zmp_desired
        tick = self.walker.tick(nxt[0], nxt[1], pushes=pushes)
        self._zmp_margin[k] = self._polygon_margin(tick)
        g = self.options.stabilizer
        if self.stabilizer is not None and (g.cop_admittance > 0.0 or g.force_admittance > 0.0):
            self._damp_feet(tick)
        moved = getattr(self.walker, "frame_moved", None)
        if moved is not None:  # the frame moved (BlindOptions.carry_reference): the
            # model's CoM and the observer's positions re-expressed in the new frame
            nxt = nxt.copy()
            nxt[0] += moved[0]
            nxt[1] += moved[1]
            self.observer.shift(moved[0])
            if self.stabilizer is not None:
                self.stabilizer.shift(moved[0], moved[1])
        self._state = nxt
        self._next_state[k] = nxt  # the model/reference state the next tick starts from
        self._frame_origin[k] = self.walker.frame.origin
        com_p, vel_p, zmp_p = self.walker.in_plan(tick)
        if self._momentum is not None:
            self._measure_momentum(tick)
        self._com, self._vel, self._com_world = com_p, vel_p, tick.com
        if zmp_p is not None:
            self._zmp = zmp_p
        # |x_u - x_z| of the recorded tick, Eq. (2)
        div = float(np.max(np.abs(rec["com"][k] + rec["com_velocity"][k] / self.gait.eta
                                  - rec["zmp"][k])))
        if self._diverged_at is None and div > self.gait.divergence_threshold:
            self._diverged_at = t
        self.k = k + 1
        if tick.fell and self._fall is None:
            self._fall = tick.fall
            self._other_events.append({"type": "fall", "t": round(float(tick.fall.time), 6),
                                       "reason": tick.fall.reason,
                                       "tilt_deg": float(np.degrees(tick.fall.tilt)),
                                       "com_height": tick.fall.com_height})
            if opt.stop_on_fall:
                self._stopped = True
        self._wall += time.perf_counter() - wall0
        return DartTick(k=k, t=t, com=com, com_velocity=vel, zmp=zmp, state=state,
                        w=w_true, w_hat=w_hat, w_m=np.asarray(w_m, dtype=float),
                        feasible=out.feasible, force=force, pushes=tuple(pushes), output=out,
                        fell=tick.fell)

    def _polygon_margin(self, tick) -> float:
        """Signed distance (m, positive inside) of the tick's contact ZMP (exact, world x-y)
        to the edge of the support polygon: the convex hull of the soles that touched
        the ground during the tick (NaN without contact)."""
        if tick.zmp is None:
            return np.nan
        loaded = (tick.measurement.left_force > 0.0, tick.measurement.right_force > 0.0)
        corners = [sole_corners(self._soles[s].getWorldTransform())
                   for s, on in zip(("L", "R"), loaded, strict=True) if on]
        if not corners:
            return np.nan
        return polygon_distance(tick.zmp[:2], np.vstack(corners), hull=len(corners) > 1)

    def _damp_feet(self, tick) -> None:
        """Foot damping and force difference control from each sole's measured wrench."""
        walker = self.walker
        noise = self.sensors.noise.zmp
        wr = foot_wrenches(walker.sensor, self._soles, walker.substeps, noise, self._cop_rng)
        tfs = {s: self._soles[s].getWorldTransform() for s in ("L", "R")}
        corners = {s: sole_corners(tfs[s]) for s in tfs}
        rots = {s: np.asarray(tfs[s].rotation()) for s in tfs}
        t_next = walker.time
        stance = {s: walker.in_stance(s, t_next) for s in ("L", "R")}
        # the desired ZMP in world x-y (the stabilizer works in plan coordinates)
        zd = self.stabilizer.zmp_desired
        world = walker.frame.to_world((float(zd[0]), float(zd[1]), 0.0))
        self.stabilizer.damp_feet(wr, corners, rots, stance, zmp=np.asarray(world[:2]))

    def _measure_momentum(self, tick) -> None:
        """Normal contact force (mean over the tick) and ``L_dot`` over the tick in the
        support frame, noisy (for :func:`~ismpc_edu.dart.centroidal.lip_residual`)."""
        rot = self.walker.frame.rotation
        normal = float(rot[:, 2] @ np.asarray(tick.measurement.total_force, dtype=float))
        f_n, ang = self.sensors.measure_momentum(normal, self._momentum.angular_momentum())
        rate = rot.T @ (ang - self._momentum_prev) / self.dt
        self._momentum_prev = ang
        self._lip_input = (f_n, rate)

    def _feedback_state(self, est: np.ndarray, com_m: np.ndarray, vel_m: np.ndarray,
                        zmp_m: np.ndarray) -> np.ndarray:
        """The state ``(x_c, xdot_c, x_z)`` IS-MPC is fed (``DartOptions.feedback``)."""
        fb = self.options.feedback
        if fb == "estimate":  # observer CoM, IS-MPC's own (commanded) ZMP
            return np.array([est[0], est[1], self._state[2]])
        if fb == "observer":
            return est[:3].copy()
        meas = np.array([com_m[:2], vel_m[:2], zmp_m[:2]])
        if fb == "measured":
            return meas
        if fb == "blend":  # the model state pulled towards the measurements
            gains = np.asarray(self.options.blend_gains, dtype=float)[:, None]
            return self._state + gains * (meas - self._state)
        return self._state.copy()  # "model": the prediction model's own roll-out

    def _reference(self, state: np.ndarray, out: StepOutput, w_m, w_hat,
                   zmp_measured=None) -> np.ndarray:
        """The CoM reference at ``t_{k+1}`` for the kinematic controller: the model from
        ``state`` over one tick with the first ZMP velocity and the acceleration the
        whole-body layer lets the CoM take (``DartOptions.wholebody``).

        With the stabilizer (``feedback="estimate"``) the CoM and its velocity are the
        stabilizer's reference (DCM feedback on IS-MPC's ZMP, :mod:`.stabilizer`) and the
        ZMP is IS-MPC's own commanded one, carried to the next tick."""
        if self.stabilizer is not None:
            if self.options.wholebody == "admittance":
                w = w_m if self.options.reference_w == "w_m" else w_hat
            else:
                w = w_m
            est = self.observer.state
            ref = self.stabilizer.reference(est[0], est[1], state[2], out.zmp_velocity,
                                            np.asarray(w, dtype=float), zmp_measured)
            own = self.controller.integrate_model(state, out.zmp_velocity, w_m)
            return np.array([ref[0], ref[1], own[2]])
        if self.options.wholebody == "admittance":
            w = w_m if self.options.reference_w == "w_m" else w_hat
            return self.controller.model.step(state, out.zmp_velocity,
                                              np.asarray(w, dtype=float))
        # "stiff": the prediction model itself, Eq. (16) with w_m (robust) or Eq. (4)
        return self.controller.integrate_model(state, out.zmp_velocity, w_m)

    def run(self, callback: TickCallback | None = None,
            progress: Callable[[int, int], None] | None = None) -> SimulationResult:
        """Run the remaining ticks; ``callback(loop, tick)`` after each; ``progress(k, n)``
        every 25 ticks and at the end.  Returns :meth:`result`."""
        while not self.done:
            tick = self.step()
            if callback is not None:
                callback(self, tick)
            if progress is not None and tick.k % 25 == 0:
                progress(tick.k, self.n_ticks)
        if progress is not None:
            progress(self.n_ticks, self.n_ticks)
        return self.result()

    # ------------------------------------------------------------------ result
    def _polygon_summary(self, last: int) -> dict:
        """Ticks with the contact ZMP outside the support polygon, the largest excursion
        and the smallest margin inside (m)."""
        m = self._zmp_margin[:last]
        m = m[np.isfinite(m)]
        out = m[m < -POLYGON_TOLERANCE]
        return {"zmp_outside_polygon_ticks": int(out.size),
                "zmp_at_polygon_edge_ticks": int(np.sum(m < EDGE_MARGIN)),
                "zmp_outside_polygon_max_m": float(-out.min()) if out.size else 0.0,
                "zmp_polygon_margin_min_m": float(m.min()) if m.size else None}

    def result(self) -> SimulationResult:
        """The :class:`~ismpc_edu.sim.result.SimulationResult` of the ticks run so far."""
        last = self.k
        sl = slice(0, last)
        rec = {k: v[sl].copy() for k, v in self._rec.items()}
        t_arr = self.dt * np.arange(last)
        fill_derived_series(rec, self.gait.eta, self.plan, self.gait.zmp_box, t_arr)
        fall = self._fall
        end = fall.time if fall is not None else self.walker.time
        wt = self.walk_plan.times
        steps_done = int(np.sum(wt[:, 1] <= end + 1e-9)) if len(self.walk_plan.steps) else 0
        w_push = self.disturbance.value(1e9) if self.terrain is None else np.zeros(2)
        extra = {
            "fell": fall is not None,
            "fall_time": None if fall is None else round(float(fall.time), 6),
            "steps_completed": steps_done,
            "distance_m": float(self._com[0] - rec["com"][0, 0]) if last else 0.0,
            "push_start": self.scenario.push_start,
            "push_force_n": float(self.mass * np.max(np.abs(w_push))),
            "push_point": self.scenario.push_point,
            "total_mass_kg": self.mass,
            "walking_height_m": self.gait.com_height,
            "physics_dt": self.options.physics.time_step,
            "collision_detector": self.options.physics.collision_detector,
            "midrange_source": self.source,
            "feedback": self.options.feedback, "wholebody": self.options.wholebody,
            "mpc_state": self._mpc_state[sl].copy(),
            "next_state": self._next_state[sl].copy(),
            "model_next": self._model_next[sl].copy(),
            "frame_origin": self._frame_origin[sl].copy(), "estimate": self._estimate[sl].copy(),
            "com_ref": rec["com_ref"], "zmp_ref": rec["zmp_ref"],
            "com_z": self._com_z[sl].copy(), "force": self._force[sl].copy(),
            "com_world": self._com_world_rec[sl].copy(),
            "frame_pitch": self._pitch[sl].copy(),
            # the referee's record (after the loop: the controller never reads the terrain)
            "slope_under_com": (np.asarray(self.terrain.slope(self._com_world_rec[sl, 0]),
                                           dtype=float).reshape(-1)
                                if self.terrain is not None else np.zeros(last)),
            "touchdowns": list(self.walker.touchdowns),
            **self._polygon_summary(last),
            "zmp_margin": self._zmp_margin[sl].copy(),
            "zmp_desired": self._zmp_desired[sl].copy(),
            "qp_end_lower": self._qp_end_lower[sl].copy(),
            "qp_end_upper": self._qp_end_upper[sl].copy(),
            **self.extra,
        }
        if self._q is not None:
            skel = self.walker.skel
            extra.update(q=self._q[sl].copy(), dq=self._dq[sl].copy(),
                         joint_names=[skel.getDof(i).getName()
                                      for i in range(skel.getNumDofs())])
        keep = ("com_ref", "zmp_ref")
        res = SimulationResult(
            label=self.label, plant="dart", gait=self.gait, plan=self.plan, t=t_arr,
            feasible=self._feas[sl].copy(), events=list(self.controller.events),
            other_events=list(self._other_events), wall_s=self._wall,
            diverged_at=self._diverged_at, extra=extra,
            **{k: v for k, v in rec.items() if k not in keep},
        )
        if self.done:  # why each infeasible QP was infeasible (ismpc_edu.dart.infeasibility)
            res.extra["infeasibility"] = diagnose(res, self.controller).summary()
        return res
