"""A stabilizer between IS-MPC and the kinematic layer, driven by the robot's sensors.

The DART NAO is position controlled (SERVO joints, like the real NAO and HRP-2/HRP-4):
it has no joint torque control.  It balances the way such robots do (facts from Kajita
et al., IROS 2010, "Biped walking stabilization based on linear inverted pendulum
tracking", and Caron et al., ICRA 2019, the HRP-4 ``lipm_walking_controller``): a
stabilizer between the pattern generator and the joints, with three parts.

1. **DCM (capture-point) feedback** on the ZMP command.  IS-MPC commands the ZMP
   ``z_mpc`` (its own ZMP state).  The stabilizer keeps a *pattern* ``(c_p, cdot_p)``,
   the LIP (9) integrated with ``z_mpc``, IS-MPC's ZMP velocity and ``w``, and a
   *command* ``(c_r, cdot_r)``, the same LIP integrated with the corrected ZMP

   .. math:: z_d = z_{mpc} + k\\,(\\hat\\xi - \\xi_p), \\qquad k = ``dcm_gain``,

   ``xi_p = c_p + cdot_p / eta`` and ``xi_hat = c_hat + cdot_hat / eta`` the observer's.
   The kinematic layer tracks the command (the robot is position controlled), so the
   command realises ``z_d``.  With ``xi_dot = eta (xi - z)`` for the robot (ZMP ``z_d``)
   and for the pattern (ZMP ``z_mpc``), the DCM error ``xi_e = xi - xi_p`` obeys
   ``xi_e_dot = eta (1 - k) xi_e``: it decays at the rate ``eta (k - 1)`` for ``k > 1``
   (``k = 1`` stops its growth, ``k < 1`` lets it diverge at ``eta (1 - k)``); with
   ``z_d`` held over a tick ``dt``, exactly ``xi_e <- (e^{eta dt} + k (1 - e^{eta dt}))
   xi_e``.  Tuning rule: ``k = 1 + 1 / (eta T_xi)`` for a DCM error time constant
   ``T_xi`` (``k = 2``: ``T_xi = 1 / eta``, 0.16 s at ``eta = 6.14``); the noise of
   ``xi_hat`` moves ``z_d`` by ``k`` times as much.  The correction is clipped to
   ``max_zmp_offset``.  The LIP is integrated with the observer's ``w_hat``: the CoM
   yields to the estimated external force (the CoM admittance of
   ``wholebody="admittance"``, driven by the measured ZMP through the observer).

1b. **ZMP feedback** from the measured contact ZMP (the feet's force sensors): the
   command is integrated with ``z_d - k_z e``, ``e = z_meas - z_d`` the contact ZMP's
   excess over the desired ZMP of the last tick.  Why it acts: the robot tracks the
   command, so its CoM acceleration is the command's, ``eta^2 (c - z_d + k_z e) + w``,
   and the contact ZMP of a LIP with that acceleration moves by ``-k_z e``: with one
   tick of delay ``e <- -k_z e + e_0`` (``e_0`` what the LIP does not model: the swing
   leg, the slope, ``w_hat - w``), stable for ``k_z < 1``, the steady error
   ``e_0 / (1 + k_z)``.  Tuning rule: ``k_z = 0.5`` (the pole at -0.5, settled in a few
   ticks, noise of ``z_meas`` passed at half).  The correction is clipped to
   ``max_zmp_offset``.  The CoM then leaves the pattern where the contact demands it,
   and IS-MPC, fed the estimated CoM, sees it and re-plans.

2. **ZMP distribution** in double support (Kajita 2010): the desired ZMP ``z_d`` is split
   between the feet with the ratio ``alpha`` of its projection on the segment between the
   two sole centres (``alpha = 1``: all on the left).  Each foot's desired normal force is
   ``alpha F`` and ``(1 - alpha) F`` with ``F`` the measured total normal force, and its
   desired centre of pressure is the point of its sole rectangle closest to ``z_d``.

3. **Foot damping control** of each foot in contact from its measured wrench (DART's
   contact forces plus the noise of :mod:`ismpc_edu.dart.sensing`, standing in for the
   NAO's four FSRs per foot):

   * ankle pitch and roll (CoP damping): the sole target turns by
     ``theta_dot = cop_admittance * (p_meas - p_des) - theta / foot_return_time`` about
     the sole's y (pitch, from the x error) and x axes (roll, from the y error),
     ``|theta| <= max_foot_tilt``.  A CoP ahead of its desired point turns the toe up
     (the foot yields to the excess torque).  Tuning rule: with a contact rotational
     stiffness ``K_r`` (N m/rad) and load ``F`` the CoP error decays with the time
     constant ``T_cop = 1 / (cop_admittance K_r / F)``; on DART's rigid contact ``K_r`` is
     large and unknown, so the gain is set from the rate instead: a CoP error of half the
     sole width (39 mm) turns the foot at ``0.039 * cop_admittance`` rad/s (default
     2 rad/(m s): 0.08 rad/s, 0.8 mrad per tick), and the leak ``foot_return_time``
     (default 0.2 s) brings the foot back to its planned orientation when the error is
     gone (Kajita's ``-theta / T``).  ``cop_admittance = 0`` turns it off.
   * foot force difference control (double support): the two soles' heights move
     apart by ``dz_dot = force_admittance * ((f_L - f_R)_meas - (f_L - f_R)_des)
     - dz / force_return_time`` (the left foot up by ``dz / 2``, the right down), so the
     load is shared as the distribution asks, instead of two rigid feet held by stiff
     servos fighting for it.  Tuning rule: with a vertical contact stiffness ``K_z``
     (N/m) the force error decays with ``T_f = 1 / (force_admittance K_z)``; on rigid
     contact, from the rate: a 10 N error moves the feet at ``10 * force_admittance``
     m/s (default 1e-4 m/(N s): 1 mm/s).

Measured choice of the defaults
-------------------------------
On the ``nao_dart`` gait, ``--scenario none``, 10 s, nominal IS-MPC, noise seeds 0-4
(``python -m ismpc_edu.dart.outcomes`` prints the same quantities):

* all three parts off (the defaults): 5/5 walk, 0 ticks of contact ZMP outside the
  support polygon, 12-30 ticks within 1 mm of its edge, 0-6 infeasible QPs per run;
* DCM feedback ``k = 1.5``: 5/5 walk, up to 72 edge ticks; ``k = 2``: 2/5 fall (5.3 and
  9.8 s);
* foot damping ``cop_admittance = 2`` (seed 0): walks, but 285 edge ticks and 30 mm RMS
  between commanded and measured ZMP (9 mm off); the opposite sign falls within 2.4 s;
  with ``k = 2`` and ``cop_admittance = 0.3``: 3/5 fall;
* force difference ``force_admittance = 1e-4`` (seed 0): 76 edge ticks; with ``k = 2``
  and ``2e-5``: 4/5 fall.

Why: the DART NAO has servo (velocity-controlled) joints and rigid contacts.  The
damping controls of Kajita 2010 move the centre of pressure through a compliance (the
ankle's, the sole's rubber) that this model does not have: a tilt command on a loaded
rigid sole rocks it onto an edge, or turns the body about it while the CoM task holds
the CoM.  And the CoM follows its command to 0.1-0.2 mm, so the robot's DCM is the
command's: the DCM loop is closed by IS-MPC itself, re-planned from ``xi_hat`` every
tick, and a second DCM loop on top adds noise.  The parts stay available (``--set``
names of :data:`STABILIZER_GAIN_HELP`) for a model with compliance and for the
sensitivity maps.

The gains are :class:`StabilizerGains` (``DartOptions.stabilizer``); the
:class:`Stabilizer` is used by :class:`~ismpc_edu.dart.closed_loop.DartClosedLoop` with
``DartOptions.feedback = "estimate"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.exceptions import check_range
from ismpc_edu.dart.nao_description import SOLE_OFFSET_X, SOLE_SIZE

__all__ = ["StabilizerGains", "Stabilizer", "FootWrench", "foot_wrenches",
           "sole_corners", "polygon_distance", "STABILIZER_GAIN_HELP"]

#: ``--set`` name -> (unit, range, meaning) of each stabilizer gain (for ``--help``)
STABILIZER_GAIN_HELP = {
    "dcm_gain": ("1", (0.0, 10.0), "DCM feedback k: z_d = z_mpc + k (xi_hat - xi_ref); "
                 "the DCM error decays at eta (k - 1)"),
    "max_zmp_offset": ("m", (0.0, 0.1), "largest DCM (and ZMP feedback) correction of the "
                       "ZMP"),
    "zmp_feedback": ("1", (0.0, 0.95), "ZMP feedback k_z: the CoM command is integrated "
                     "with z_d - k_z (z_measured - z_d), so the contact ZMP error decays by "
                     "-k_z per tick (0: off)"),
    "cop_admittance": ("rad/(m s)", (0.0, 50.0), "foot damping: sole tilt rate per metre "
                       "of CoP error (0: off)"),
    "foot_return_time": ("s", (0.01, 10.0), "leak time constant of the foot tilt"),
    "max_foot_tilt": ("rad", (0.0, 0.2), "largest foot tilt of the damping control"),
    "force_admittance": ("m/(N s)", (0.0, 0.01), "foot force difference control: height "
                         "difference rate per newton of error (0: off)"),
    "force_return_time": ("s", (0.01, 10.0), "leak time constant of the height difference"),
    "max_height_offset": ("m", (0.0, 0.02), "largest foot height difference"),
}


@dataclass(frozen=True)
class StabilizerGains:
    """Gains of the :class:`Stabilizer` (derivations in the module docstring).

    Attributes
    ----------
    dcm_gain : float
        DCM feedback gain ``k`` (dimensionless), in [0, 10].  ``k > 1``: the DCM error
        decays at ``eta (k - 1)``; 0 (default, module docstring) turns it off.
    max_zmp_offset : float
        Largest DCM correction of the ZMP command per axis, m (and, separately, largest
        ZMP feedback correction).
    zmp_feedback : float
        ZMP feedback gain ``k_z`` in [0, 0.95] (module docstring, part 1b); 0 turns it
        off.
    cop_admittance : float
        Foot damping (CoP) gain, rad/s of sole tilt per metre of CoP error, >= 0.
    foot_return_time : float
        Leak time constant of the foot tilt, s.
    max_foot_tilt : float
        Largest tilt of a sole by the damping control, rad.
    force_admittance : float
        Foot force difference gain, m/s of height difference per newton of error, >= 0.
    force_return_time : float
        Leak time constant of the height difference, s.
    max_height_offset : float
        Largest height difference between the soles, m.
    """

    dcm_gain: float = 0.0
    max_zmp_offset: float = 0.03
    zmp_feedback: float = 0.0
    cop_admittance: float = 0.0
    foot_return_time: float = 0.2
    max_foot_tilt: float = 0.05
    force_admittance: float = 0.0
    force_return_time: float = 0.2
    max_height_offset: float = 0.005

    def __post_init__(self) -> None:
        for name, (unit, (lo, hi), _) in STABILIZER_GAIN_HELP.items():
            check_range(name, getattr(self, name), lo, hi,
                        unit="" if unit == "1" else unit)

    @classmethod
    def off(cls) -> StabilizerGains:
        """No feedback: the reference is the LIP integrated with IS-MPC's ZMP."""
        return cls(dcm_gain=0.0, cop_admittance=0.0, force_admittance=0.0)


@dataclass
class FootWrench:
    """One sole's contact wrench over the last tick, in the world frame.

    Attributes
    ----------
    normal : float
        Mean normal (vertical) force, N.
    cop : (2,) ndarray
        Centre of pressure (x, y) on the plane of the sole, world frame, m (the sole
        centre when unloaded).
    cop_local : (2,) ndarray
        The centre of pressure in the sole frame (x forward, y left), m.
    """

    normal: float
    cop: np.ndarray
    cop_local: np.ndarray


def sole_corners(transform) -> np.ndarray:
    """The four corners (4, 2) (x, y, world) of a sole box from its frame's transform."""
    r = np.asarray(transform.rotation())
    o = np.asarray(transform.translation())
    hx, hy = 0.5 * SOLE_SIZE[0], 0.5 * SOLE_SIZE[1]
    loc = np.array([[SOLE_OFFSET_X - hx, -hy, 0.0], [SOLE_OFFSET_X + hx, -hy, 0.0],
                    [SOLE_OFFSET_X + hx, hy, 0.0], [SOLE_OFFSET_X - hx, hy, 0.0]])
    return (o + loc @ r.T)[:, :2]


def foot_wrenches(sensor, soles: dict, substeps: int, noise_std: float = 0.0,
                  rng: np.random.Generator | None = None) -> dict[str, FootWrench]:
    """Per sole (``"L"``, ``"R"``): the mean contact wrench of the last tick from the
    :class:`~ismpc_edu.dart.measure.ContactSensor`'s points, with white noise of std
    ``noise_std`` (m) on each centre of pressure (the FSR noise of
    :class:`~ismpc_edu.dart.sensing.SensorNoise`)."""
    out = {}
    lp = sensor.last_points
    names = np.array(sensor.last_names) if lp is not None else np.array([])
    for side, body in (("L", "l_sole"), ("R", "r_sole")):
        tf = soles[side].getWorldTransform()
        r, o = np.asarray(tf.rotation()), np.asarray(tf.translation())
        centre = o + r[:, 0] * SOLE_OFFSET_X
        normal, local = 0.0, np.array([SOLE_OFFSET_X, 0.0])
        if lp is not None:
            sel = names == body
            if sel.any():
                pts, frc = lp[0][sel], lp[1][sel]
                fn = frc @ r[:, 2]
                total = float(fn.sum())
                if total > 1e-9:
                    rel = (pts - o) @ r
                    local = (fn @ rel[:, :2]) / total
                    normal = total / max(substeps, 1)
        if rng is not None and noise_std > 0.0:
            local = local + noise_std * rng.standard_normal(2)
        cop = (o + r[:, :2] @ local)[:2]
        if normal == 0.0:
            cop = centre[:2]
        out[side] = FootWrench(normal, cop, local)
    return out


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _hull(points) -> list[tuple[float, float]]:
    """Convex hull (counter-clockwise vertices) of a few 2-D points (Andrew's monotone
    chain), as Python floats: the referee calls it every tick on 4-8 points, where numpy's
    per-call overhead is most of the cost."""
    pts = sorted(map(tuple, np.asarray(points, dtype=float).tolist()))
    if len(pts) <= 2:
        return pts
    lower: list = []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def polygon_distance(point, polygon, hull: bool = True) -> float:
    """Signed distance (m) of ``point`` (2,) to the boundary of the convex hull of
    ``polygon`` (n, 2): positive inside, negative outside.  ``hull=False``: ``polygon``
    is already convex with its vertices counter-clockwise (one sole's corners)."""
    px, py = float(point[0]), float(point[1])
    v = _hull(polygon) if hull else np.asarray(polygon, dtype=float).tolist()
    n = len(v)
    inside, worst_side, nearest = True, math.inf, math.inf
    for i in range(n):
        ax, ay = v[i]
        bx, by = v[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        length = math.hypot(ex, ey)
        # signed distance to the edge's line (counter-clockwise: inside is on the left)
        side = (ex * (py - ay) - ey * (px - ax)) / length
        worst_side = min(worst_side, side)
        inside = inside and side >= 0.0
        s = min(max(((px - ax) * ex + (py - ay) * ey) / (length * length), 0.0), 1.0)
        nearest = min(nearest, math.hypot(ax + s * ex - px, ay + s * ey - py))
    return worst_side if inside else -nearest


def _closest_in_rectangle(point: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """The point of the rectangle ``corners`` (4, 2; in order) closest to ``point``."""
    o = corners[0]
    ex, ey = corners[1] - o, corners[3] - o
    lx, ly = float(np.linalg.norm(ex)), float(np.linalg.norm(ey))
    ux, uy = ex / lx, ey / ly
    d = point - o
    return o + ux * np.clip(d @ ux, 0.0, lx) + uy * np.clip(d @ uy, 0.0, ly)


@dataclass
class FootCommand:
    """The stabilizer's offsets of one stance sole: tilt (roll, pitch) in rad about the
    sole's x and y axes, height offset in m along the world z."""

    tilt: np.ndarray = field(default_factory=lambda: np.zeros(2))
    tilt_rate: np.ndarray = field(default_factory=lambda: np.zeros(2))
    height: float = 0.0
    height_rate: float = 0.0


class Stabilizer:
    """DCM feedback, ZMP distribution and foot damping (module docstring).

    Parameters
    ----------
    gains : StabilizerGains
        The gains.
    model : DiscreteLIP
        The LIP over one control tick (IS-MPC's ``controller.model``).
    eta : float
        LIP natural frequency, 1/s.
    dt : float
        Control period, s.
    """

    def __init__(self, gains: StabilizerGains, model, eta: float, dt: float) -> None:
        self.gains, self.model, self.eta, self.dt = gains, model, eta, dt
        self.com = np.zeros(2)
        self.com_velocity = np.zeros(2)
        self.pattern_com = np.zeros(2)
        self.pattern_velocity = np.zeros(2)
        self.zmp_desired = np.zeros(2)
        self.zmp_error = np.zeros(2)
        self._zmp_applied: np.ndarray | None = None
        self.dcm_error = np.zeros(2)
        self.feet = {"L": FootCommand(), "R": FootCommand()}

    def reset(self, com, com_velocity) -> None:
        """Start the CoM reference at ``com`` (2,) with velocity ``com_velocity`` (2,)."""
        self.com = np.asarray(com, dtype=float)[:2].copy()
        self.com_velocity = np.asarray(com_velocity, dtype=float)[:2].copy()
        self.pattern_com, self.pattern_velocity = self.com.copy(), self.com_velocity.copy()
        self.feet = {"L": FootCommand(), "R": FootCommand()}

    def shift(self, offset, velocity_offset=(0.0, 0.0)) -> None:
        """Re-express the CoM reference after a move of the plan frame."""
        self.com = self.com + np.asarray(offset, dtype=float)
        self.com_velocity = self.com_velocity + np.asarray(velocity_offset, dtype=float)
        self.pattern_com = self.pattern_com + np.asarray(offset, dtype=float)
        if self._zmp_applied is not None:
            self._zmp_applied = self._zmp_applied + np.asarray(offset, dtype=float)[:2]
        self.pattern_velocity = self.pattern_velocity + np.asarray(velocity_offset,
                                                                   dtype=float)

    def reference(self, com_hat, com_velocity_hat, zmp_command, zmp_velocity,
                  w, zmp_measured=None) -> np.ndarray:
        """One tick of the CoM reference: DCM feedback on IS-MPC's ZMP ``zmp_command``
        (2,) at ``t_k``, ZMP feedback from ``zmp_measured`` (2,; the contact ZMP over the
        last tick, when the last desired ZMP applied), then the LIP over the tick with
        IS-MPC's ``zmp_velocity`` (2,) and the disturbance ``w`` (2,).  Returns ``(c,
        cdot, z)`` (3, 2) at ``t_{k+1}`` (``z`` the desired ZMP carried over the tick)."""
        g = self.gains
        zmp_push = np.zeros(2)
        if g.zmp_feedback > 0.0 and zmp_measured is not None and self._zmp_applied is not None:
            self.zmp_error = np.asarray(zmp_measured, dtype=float)[:2] - self._zmp_applied
            zmp_push = np.clip(-g.zmp_feedback * self.zmp_error, -g.max_zmp_offset,
                               g.max_zmp_offset)
        zd = np.asarray(zmp_velocity, dtype=float)
        w = np.asarray(w, dtype=float)
        z_mpc = np.asarray(zmp_command, dtype=float)
        xi_hat = np.asarray(com_hat, dtype=float) + np.asarray(com_velocity_hat) / self.eta
        xi_ref = self.pattern_com + self.pattern_velocity / self.eta
        self.dcm_error = xi_hat - xi_ref
        offset = np.clip(g.dcm_gain * self.dcm_error, -g.max_zmp_offset, g.max_zmp_offset)
        self.zmp_desired = z_mpc + offset
        # the pattern: the LIP with IS-MPC's ZMP; the command: with the corrected ZMP
        pat = self.model.step(np.array([self.pattern_com, self.pattern_velocity, z_mpc]),
                              zd, w)
        # the command is integrated with the desired ZMP less the contact ZMP's excess:
        # its acceleration changes by eta^2 k_z e, which moves the contact ZMP by -k_z e
        self._zmp_applied = self.zmp_desired
        nxt = self.model.step(np.array([self.com, self.com_velocity,
                                        self.zmp_desired + zmp_push]), zd, w)
        self.pattern_com, self.pattern_velocity = pat[0].copy(), pat[1].copy()
        self.com, self.com_velocity = nxt[0].copy(), nxt[1].copy()
        return nxt

    def distribution(self, zmp, corners: dict[str, np.ndarray],
                     loaded: dict[str, bool]) -> tuple[float, dict[str, np.ndarray]]:
        """``alpha`` (the left foot's share of the load) and each loaded foot's desired
        CoP (world x, y) for the desired ZMP ``zmp`` (2,)."""
        z = np.asarray(zmp, dtype=float)[:2]
        centre = {s: corners[s].mean(axis=0) for s in corners}
        if loaded["L"] and loaded["R"]:
            d = centre["L"] - centre["R"]
            alpha = float(np.clip((z - centre["R"]) @ d / max(d @ d, 1e-12), 0.0, 1.0))
        else:
            alpha = 1.0 if loaded["L"] else 0.0
        cops = {s: _closest_in_rectangle(z, corners[s]) for s in corners if loaded[s]}
        return alpha, cops

    def damp_feet(self, wrenches: dict[str, FootWrench], corners: dict[str, np.ndarray],
                  sole_rotations: dict[str, np.ndarray], stance: dict[str, bool],
                  zmp=None) -> dict[str, FootCommand]:
        """Update the foot damping and force difference control from the measured
        ``wrenches`` and the desired ZMP ``zmp`` (2,; world x-y, default that of the last
        :meth:`reference`).

        ``stance[s]``: sole ``s`` is a landed stance foot (a swing foot's offsets return
        to zero).  Returns the per-foot offsets."""
        g, dt = self.gains, self.dt
        loaded = {s: stance[s] and wrenches[s].normal > 2.0 for s in ("L", "R")}
        zmp = self.zmp_desired if zmp is None else zmp
        alpha, cops = self.distribution(zmp, corners, loaded)
        for s in ("L", "R"):
            fc = self.feet[s]
            rate = -fc.tilt / g.foot_return_time
            if loaded[s] and g.cop_admittance > 0.0:
                err_world = wrenches[s].cop - cops[s]
                r = sole_rotations[s]
                err = r[:2, :2].T @ err_world  # in the sole's axes (x forward, y left)
                # CoP ahead (+x) -> toe up = negative pitch about +y ... sign below
                rate = rate + g.cop_admittance * np.array([err[1], -err[0]])
            if not stance[s]:
                rate = -fc.tilt / g.foot_return_time
            fc.tilt_rate = rate
            fc.tilt = np.clip(fc.tilt + dt * rate, -g.max_foot_tilt, g.max_foot_tilt)
        # force difference control (double support only)
        both = loaded["L"] and loaded["R"]
        dz = self.feet["L"].height - self.feet["R"].height
        rate = -dz / g.force_return_time
        if both and g.force_admittance > 0.0:
            total = wrenches["L"].normal + wrenches["R"].normal
            want = (2.0 * alpha - 1.0) * total
            meas = wrenches["L"].normal - wrenches["R"].normal
            # more load on the left than wanted -> raise the left (unload it)
            rate = rate + g.force_admittance * (meas - want)
        dz = float(np.clip(dz + dt * rate, -g.max_height_offset, g.max_height_offset))
        for s, sign in (("L", 0.5), ("R", -0.5)):
            self.feet[s].height = sign * dz
            self.feet[s].height_rate = sign * rate
        return self.feet
