"""LIP closed loop: IS-MPC at the control rate on the perturbed LIP (9).

Each tick ``t_k = k * control_dt``:

1. the plant state ``(x_c, xdot_c, x_z)`` is measured (exactly, or with noise);
2. the observer updates ``w_hat`` from the measured CoM and ZMP;
3. ``w_m^k`` is taken from the observer, the disturbance's known mid-range (oracle), or 0;
4. IS-MPC returns ``xdot_z^k`` (or records an infeasibility and applies its fallback);
5. the plant integrates Eq. (9) exactly over the tick with the *true* disturbance
   (held over the tick) and the ZMP velocity (:class:`~ismpc_edu.core.lip.DiscreteLIP`).

A run stops early once ``|x_u - x_z|`` exceeds 10x the divergence threshold (the CoM has
run away; ``diverged_at`` records when it first crossed the threshold).

Loops that share their first ticks (pushes of different sizes from the same time on) can
share them too: :func:`loop_prefix` runs the common ticks once, and
``simulate_lip(..., prefix=...)`` continues from there, with the same numbers as the
whole loop (the notebook 03 dashboard's w_m slider re-runs only the ticks after the push).
"""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.disturbances import Disturbance
from ismpc_edu.core.exceptions import ParameterError, check_range
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.lip import DiscreteLIP
from ismpc_edu.core.observer import DisturbanceObserver, ObserverParams
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.sim.fast_step import FastStep
from ismpc_edu.sim.result import SERIES, SimulationResult, fill_derived_series, record_tick
from ismpc_edu.sim.scenarios import CONTROLLERS, MIDRANGE_SOURCES, ScenarioOptions, make_scenario


@dataclass(frozen=True)
class LoopOptions:
    """Options of the LIP closed loop.

    Attributes
    ----------
    duration : float
        Simulated time (s).
    midrange_source : str
        ``"observer"``, ``"oracle"`` or ``"zero"``.
    solver : str
        QP backend (``"daqp"`` or ``"cvxpy"``).
    measurement_noise : float
        Std of the CoM position noise fed to the observer and controller (m).
    seed : int
        Seed of the measurement noise.
    estimate : bool or None
        Run the disturbance observer. None (default): only when ``midrange_source`` is
        ``"observer"``; otherwise ``w_hat`` is recorded as 0 and the Kalman update (about
        10 % of a LIP run) is skipped.
    """

    duration: float = 10.0
    midrange_source: str = "observer"
    solver: str = "daqp"
    measurement_noise: float = 0.0
    seed: int = 0
    estimate: bool | None = None

    def __post_init__(self) -> None:
        check_range("duration", self.duration, 0.01, 600.0, unit="s")
        if self.midrange_source not in MIDRANGE_SOURCES:
            raise ParameterError(
                f"midrange_source must be one of {MIDRANGE_SOURCES}, got {self.midrange_source!r}"
            )
        check_range("measurement_noise", self.measurement_noise, 0.0, 0.1, unit="m")


def simulate_lip(
    gait: GaitParams,
    controller: ISMPC,
    disturbance: Disturbance,
    options: LoopOptions | None = None,
    observer: DisturbanceObserver | None = None,
    label: str = "",
    prefix: LoopPrefix | None = None,
) -> SimulationResult:
    """Run the LIP closed loop with ``controller`` (see module docstring).

    ``prefix``: continue a loop whose first ticks were run by :func:`loop_prefix` (with
    ``controller`` as built, ``gait`` and ``options`` as there, and a disturbance equal
    to this one over those ticks); the result is the same, number for number, as the
    whole loop run here, at the cost of the remaining ticks only (``controller`` may
    also have been primed by :meth:`LoopPrefix.prime`, and have solved nothing since).
    ``wall_s`` is then the prefix's wall time plus this call's.
    """
    opt = options or LoopOptions()
    if prefix is None:
        loop = _Loop(gait, controller, opt, observer)
    else:
        loop = prefix.resume(gait, controller, disturbance, opt, observer)
    loop.run(controller, disturbance, loop.n)
    return loop.result(controller, label)


@dataclass
class LoopPrefix:
    """The first ticks of a LIP closed loop, to be continued by
    :func:`simulate_lip` ``(..., prefix=...)`` with other disturbances that agree with
    this one on those ticks (e.g. pushes of any size from the prefix's end on: a
    dashboard's push slider re-runs only the ticks after the push starts).

    It holds the loop's state after tick ``k - 1`` (plant, records, events, observer,
    noise generator) and the calls of the controller's persistent solvers, which are
    replayed on the continuing controller (see :meth:`ISMPC.replay_solver_calls`).
    Made by :func:`loop_prefix`; never changed by a continuation (each one copies it).
    """

    gait: GaitParams
    options: LoopOptions
    problem_key: tuple
    loop: _Loop
    solver_calls: list[tuple[int, np.ndarray, np.ndarray]]
    _primed: weakref.WeakKeyDictionary = field(default_factory=weakref.WeakKeyDictionary,
                                               repr=False)

    @property
    def ticks(self) -> int:
        """Ticks run (``t_0 .. t_{ticks-1}``)."""
        return self.loop.k

    def prime(self, controller: ISMPC) -> ISMPC:
        """Replay the prefix's solver calls on ``controller`` (as built) now, so that a
        continuation with it starts at once: the replay is most of a continuation's
        overhead (1000 solves for two 2.5 s prefixes: ~6-9 ms), and a dashboard can do it
        while it waits for the next slider move. Returns ``controller``."""
        self._check_controller(controller)
        controller.replay_solver_calls(self.solver_calls)
        self._primed[controller] = controller.solver_calls
        return controller

    def _check_controller(self, controller: ISMPC) -> None:
        if controller.problem_key() != self.problem_key:
            raise ParameterError("prefix: made with a controller for another problem "
                                 "(gait, plan, restriction, solver or mid-range use)")
        if controller.solver_calls:
            raise ParameterError("controller: a loop continued from a prefix needs a "
                                 "controller as built (its solvers are warm-started), "
                                 f"this one has solved {controller.solver_calls} QPs")

    def resume(self, gait: GaitParams, controller: ISMPC, disturbance: Disturbance,
               options: LoopOptions, observer: DisturbanceObserver | None) -> _Loop:
        """A copy of the loop state to continue with ``controller`` and ``disturbance``
        (checked: the same problem, a controller as built, the same disturbance on the
        prefix's ticks)."""
        if observer is not None:
            raise ParameterError("observer: a loop continued from a prefix uses the "
                                 "prefix's observer; pass observer=None")
        if gait != self.gait or options != self.options:
            raise ParameterError("prefix: made with another gait or other LoopOptions "
                                 "than this loop's")
        primed = self._primed.pop(controller, None) == controller.solver_calls
        if not primed:
            self._check_controller(controller)
        loop = self.loop.copy()
        rec, dt, k = loop.rec, loop.dt, loop.k
        # the disturbance must be the prefix's on its ticks (as the loop calls it)
        ticks = [(i * dt, com) for i, com in enumerate(rec["com"][:k])]
        w = np.array([disturbance.value(t, com) for t, com in ticks]).reshape(k, 2)
        bad = np.flatnonzero((w != rec["w"][:k]).any(axis=1))
        if loop.source == "oracle" and bad.size == 0:
            w_m = np.array([disturbance.midrange(t, com) for t, com in ticks]).reshape(k, 2)
            bad = np.flatnonzero((w_m != rec["w_m"][:k]).any(axis=1))
        if bad.size:
            raise ParameterError(f"disturbance: differs from the prefix's at t = "
                                 f"{bad[0] * dt:g} s, within the prefix (t < {k * dt:g} s)")
        if not primed:
            controller.replay_solver_calls(self.solver_calls)
        controller.events = list(loop.events)
        return loop


def loop_prefix(gait: GaitParams, controller: ISMPC, disturbance: Disturbance,
                until: float, options: LoopOptions | None = None,
                observer: DisturbanceObserver | None = None) -> LoopPrefix:
    """Run the ticks ``t_k < until`` of the closed loop of :func:`simulate_lip`; continue
    it with ``simulate_lip(..., prefix=...)`` and a fresh controller built like
    ``controller`` (which this call uses up)."""
    opt = options or LoopOptions()
    check_range("until", until, 0.0, opt.duration, unit="s")
    loop = _Loop(gait, controller, opt, observer)
    log = controller.solver_log = []
    try:
        loop.run(controller, disturbance, min(int(math.ceil(until / loop.dt - 1e-9)),
                                              loop.n))
    finally:
        controller.solver_log = None
    loop.events = list(controller.events)
    return LoopPrefix(gait=gait, options=opt, problem_key=controller.problem_key(),
                      loop=loop.copy(), solver_calls=log)


class _Loop:
    """State of a LIP closed loop between ticks (what :class:`LoopPrefix` keeps)."""

    def __init__(self, gait: GaitParams, controller: ISMPC, opt: LoopOptions,
                 observer: DisturbanceObserver | None) -> None:
        self.gait, self.opt = gait, opt
        self.dt = dt = gait.control_dt
        self.n = n = int(round(opt.duration / dt))
        self.plant = DiscreteLIP.build(gait.eta, dt)
        self.obs = observer or DisturbanceObserver(gait.eta, dt, ObserverParams())
        self.rng = np.random.default_rng(opt.seed)
        self.plan = controller.plan
        c0 = self.plan.zmp_centre(0.0)
        self.state = np.array([c0, [0.0, 0.0], c0])
        self.rec = {k: np.full((n, 2), np.nan) for k in SERIES}
        self.feas = np.ones((n, 2), dtype=bool)
        self.diverged_at: float | None = None
        self.source = opt.midrange_source
        self.run_observer = (opt.estimate if opt.estimate is not None
                             else (self.source == "observer" or observer is not None))
        self.k = 0  # next tick
        self.last: int | None = None  # set when the loop stopped before n
        self.events: list = []
        self.wall = 0.0
        controller.reset()

    def copy(self) -> _Loop:
        """An independent copy (arrays, observer and noise generator copied)."""
        import copy

        new = copy.copy(self)
        new.state = self.state.copy()
        new.rec = {k: v.copy() for k, v in self.rec.items()}
        new.feas = self.feas.copy()
        new.obs = copy.deepcopy(self.obs)
        new.rng = copy.deepcopy(self.rng)
        new.events = list(self.events)
        return new

    def run(self, controller: ISMPC, disturbance: Disturbance, stop: int) -> None:
        """Ticks ``self.k .. stop - 1`` (fewer if the loop stops)."""
        if self.last is not None or stop <= self.k:
            return
        opt, obs, rng, plant, rec, feas = (self.opt, self.obs, self.rng, self.plant,
                                           self.rec, self.feas)
        dt, eta = self.dt, self.gait.eta
        threshold = self.gait.divergence_threshold
        diverged_at = self.diverged_at
        source, run_observer = self.source, self.run_observer
        no_estimate = np.zeros(2)
        state = self.state
        tick = _TickRecord()
        step = FastStep(controller).step_lists  # ISMPC.step, latency-tuned
        wall0 = time.perf_counter()
        last = None
        k = self.k
        for k in range(self.k, stop):
            t = k * dt
            lists = state.tolist()
            (c0, c1), (v0, v1), (z0, z1) = lists
            if not math.isfinite(c0 + c1 + v0 + v1 + z0 + z1):  # (a NaN would pass max())
                last = k  # the last step left a non-finite state: stop before using it
                break
            div = max(abs(c0 + v0 / eta - z0), abs(c1 + v1 / eta - z1))  # |x_u - x_z|, (2)
            com = state[0]
            w_true = disturbance.value(t, com)
            meas = state
            if opt.measurement_noise > 0:
                meas = state.copy()
                meas[0] += rng.normal(0.0, opt.measurement_noise, 2)
                lists = meas.tolist()
            w_hat = obs.update(meas[0], meas[1], meas[2]) if run_observer else no_estimate
            if source == "observer":
                w_m = w_hat
            elif source == "oracle":
                w_m = disturbance.midrange(t, com)
            else:
                w_m = np.zeros(2)
            # the state was checked finite above: only w_m is left to check
            wl = _two_finite(w_m)
            if wl is None:
                if controller.use_midrange:
                    controller.step(t, meas, w_m)  # raises the ParameterError naming w_m
                wl = [0.0, 0.0]  # ignored by a controller without the mid-range
            out = step(t, lists[0], lists[1], lists[2], wl)
            sol, solved = out.solution, out.feasible
            tick.x_u_lower, tick.x_u_upper, tick.relaxation, tick.tick_bound = (
                out.x_u_lower, out.x_u_upper, out.relaxation, out.tick_bound)
            record_tick(rec, k, state[0], state[1], state[2], tick, w_true, w_hat, w_m)
            feas[k] = solved
            if diverged_at is None and div > threshold:
                diverged_at = t
            if div > 10 * threshold:
                last = k + 1
                break
            state = plant.step(state, sol[:, 0], w_true)
        else:
            k = stop
        self.wall += time.perf_counter() - wall0
        self.state, self.diverged_at = state, diverged_at
        self.k = k if last is None else last
        self.last = last

    def result(self, controller: ISMPC, label: str) -> SimulationResult:
        gait, plan = self.gait, self.plan
        last = self.n if self.last is None else self.last
        sl = slice(0, last)
        t_arr = self.dt * np.arange(self.n)
        rec = self.rec
        fill_derived_series(rec, gait.eta, plan, gait.zmp_box, t_arr[sl])
        return SimulationResult(
            label=label or ("robust" if controller.is_robust else "nominal"),
            plant="lip", gait=gait, plan=plan, t=t_arr[sl],
            feasible=self.feas[sl], events=list(controller.events), wall_s=self.wall,
            diverged_at=self.diverged_at,
            **{k: v[sl] for k, v in rec.items()},
        )


class _TickRecord:
    """The controller's per-tick values that :func:`~ismpc_edu.sim.result.record_tick` reads
    (as in a StepOutput), as lists of two; one object reused over the loop."""

    __slots__ = ("x_u_lower", "x_u_upper", "relaxation", "tick_bound")


def _two_finite(w) -> list[float] | None:
    """``w`` as two finite floats ``[x, y]``, or None (wrong shape or not finite)."""
    a = np.asarray(w, dtype=float)
    if a.shape != (2,):
        return None
    pair = a.tolist()
    return pair if math.isfinite(pair[0] + pair[1]) else None


def run_scenario(
    scenario: str = "push",
    controller: str = "robust",
    gait: GaitParams | None = None,
    robust: RobustParams | None = None,
    duration: float = 10.0,
    seed: int = 0,
    solver: str = "daqp",
    midrange_source: str | None = None,
    plan: FootstepPlan | None = None,
    scenario_options: ScenarioOptions | None = None,
) -> SimulationResult:
    """Run one of the paper's scenarios on the LIP with the nominal or robust controller.

    ``robust`` overrides the scenario's robust parameters (e.g. another r);
    ``scenario_options`` the scenario's own knobs (push magnitude and onset, ramp slopes).
    """
    from ismpc_edu.core.params import preset

    if controller not in CONTROLLERS:
        raise ParameterError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    gait = gait or preset("paper")
    sc = make_scenario(scenario, gait, seed=seed, duration=duration, options=scenario_options)
    rp = robust or sc.robust
    plan = plan or FootstepPlan.generate(gait)
    ctrl = ISMPC(gait, plan, rp if controller == "robust" else None, solver=solver)
    src = midrange_source or sc.midrange_source
    res = simulate_lip(gait, ctrl, sc.disturbance,
                       LoopOptions(duration=duration, midrange_source=src, solver=solver,
                                   seed=seed),
                       label=f"{controller} / {scenario}")
    res.extra.update({
        "scenario": scenario, "controller": controller, "push_start": sc.push_start,
        "delta_max": rp.delta_max if controller == "robust" else 0.0,
        "restriction": ctrl.restriction.name,
        "r": getattr(ctrl.restriction, "r", None),
        "disturbance": sc.disturbance.label,
    })
    return res


def minimum_initial_double_support(
    gait: GaitParams,
    robust: RobustParams | None = None,
    candidates: np.ndarray | None = None,
    steps_after: int = 3,
) -> float:
    """Shortest initial double support for which an undisturbed walk has no infeasible QP.

    Why it matters: at t = 0 the CoM rests between the feet (x_u = x_z = midpoint) while
    the plan moves the ZMP box to the first support foot during the initial double
    support; the feasibility region (8)/(21) is an e^{-eta tau}-weighted average of the
    future boxes, so if the box leaves too fast the region moves away from x_u and the
    first QPs are infeasible. A restriction shrinks the region and needs a longer start.

    Each candidate (default 0.1 .. 2.0 s by 0.05 s) is tried with an undisturbed LIP
    closed loop covering the initial double support and ``steps_after`` steps; the
    smallest candidate from which all longer ones also work is returned (inf if none).
    """
    if candidates is None:
        candidates = np.round(np.arange(0.1, 2.0001, 0.05), 3)
    ok = []
    for ids in candidates:
        g = gait.replace(initial_double_support=float(ids))
        plan = FootstepPlan.generate(g)
        ctrl = ISMPC(g, plan, robust)
        dur = float(ids) + steps_after * (g.single_support + g.double_support)
        res = simulate_lip(g, ctrl, Disturbance(), LoopOptions(duration=dur,
                                                               midrange_source="zero"))
        ok.append(bool(res.feasible.all()))
    ok_arr = np.array(ok)
    for i in range(len(candidates)):
        if ok_arr[i:].all():
            return float(candidates[i])
    return float("inf")
