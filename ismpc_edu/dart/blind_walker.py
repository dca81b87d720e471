"""A walker that does not read the terrain: plans flat, lands by contact, lives in the
frame of its support sole.

:class:`BlindWalker` is the :class:`~ismpc_edu.dart.walker.DartWalker` used by the IS-MPC
closed loop.  It never calls the terrain (only the fall detector, the referee, does):

* **Plan coordinates.** The footstep plan is flat (``z = 0``).  Everything the controller
  sees and commands is expressed in a :class:`SupportFrame`: origin at the sole frame of
  the support foot where it touched down, x axis along that sole (its measured pitch ``theta``,
  positive uphill along +x), z axis normal to it, x shifted so that the support foot sits
  at its planned x.  The LIP is written in this frame: gravity has the component
  ``-g sin(theta)`` along x, which is the disturbance ``w`` of Eq. (9) that a slope makes,
  as Sect. IV states (the paper's ``g sin(+-1.6 deg) = +-0.28 m/s^2``).
* **Support switch.** The support foot of a single support is the stance foot; in a
  double support it is the foot that just landed (the next stance foot).  At touch-down
  the frame's origin moves to the landed sole (the pitch still the old one), then the pitch
  moves linearly over the double support to the pitch at which the new sole is held (its
  measured pitch at touch-down, turned by the ankle compliance).
* **CoM.** The reference ``(x_c, y_c)`` of IS-MPC is put at height ``walking_height`` along
  the frame's normal; its velocity along the frame's axes.
* **Swing foot.** At lift-off a swing trajectory is built from the foot's pose to its
  planned footstep mapped through the current frame (so it is planned on the plane of the
  support sole) with the sole parallel to the support sole.  Touch-down is by contact: in
  the second half of the swing, a vertical load above ``touchdown_force`` freezes the foot
  where it is commanded (early contact: the ground is higher); at the planned landing
  time without
  contact, the foot waits ``descent_wait``, then goes on down along the frame's normal with
  ``descent_acceleration`` until it carries ``landed_force`` (the ground is lower).
* **Ankle compliance.** After a touch-down that met the ground off the support plane (an
  early or a late contact), in the ``flatten_window``, a sole whose contact points all lie
  near its heel (or its toe) rests on that edge: the ground under it has another slope.
  Its target turns at ``flatten_rate`` about that edge towards the ground until the points
  spread.
* **Foot orientation by contact** (``BlindOptions.settle``, default on).  After every
  touch-down, once the sole lies flat (one tick's contact points reach heel and toe under
  load), the held pose takes the sole's measured pitch, so that the frame (and ``w``)
  sees the slope and the ankle servo does not fight the ground.  Two further options are
  off by default (measured in robots/README.md): ``carry_reference`` re-expresses the
  CoM reference when the frame moves, ``ridge`` turns a sole resting on a convex kink
  (onto its longer part, or with ``ridge_side="capture"`` towards the capture point).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.dart.frame import SupportFrame, sole_pitch
from ismpc_edu.dart.geometry import Pose, exp_rot
from ismpc_edu.dart.kinematic import FootTarget, WholeBodyTarget
from ismpc_edu.dart.nao_description import SOLE_OFFSET_X
from ismpc_edu.dart.swing import SwingTrajectory
from ismpc_edu.dart.walker import DartWalker, WalkerTick

__all__ = ["SupportFrame", "BlindOptions", "BlindWalker", "sole_pitch"]


@dataclass(frozen=True)
class BlindOptions:
    """Touch-down and compliance settings of :class:`BlindWalker` (module docstring).

    Attributes
    ----------
    touchdown_force : float
        Vertical load on the swing sole that counts as an early touch-down, N.
    landed_force : float
        Load that counts as touch-down once the swing is over, N.
    clearance : float
        The swing ends this much above the support plane, m.
    descent_wait : float
        A foot still unloaded at the end of its swing waits this long before it goes on
        down (on flat ground a swing foot lags its target and takes the load within about
        50 ms), s.
    descent_acceleration : float
        Then it goes on down with this acceleration from rest (a ground 2 mm lower is met
        63 ms later), m/s^2.
    edge_margin : float
        A sole whose contact points all lie this close to its heel or to its toe rests on
        that edge, m.
    edge_ticks : int
        Ticks of contact points needed to decide.
    flatten_rate : float
        Pitch rate of the ankle compliance, rad/s (0: no compliance).
    flatten_window : float
        The compliance acts in this time after touch-down (about the double support), s.
    settle : bool
        Foot orientation by contact: once, in the ``flatten_window`` after a touch-down,
        when in one tick the sole carries more than ``touchdown_force`` on contact points
        that reach both its heel and its toe (it lies flat on the ground), the held pose
        takes the sole's measured pitch.  Without it a sole
        that landed on time keeps the pitch it was commanded (the support plane's), so on
        a ramp the frame, and ``w``, never see the slope, and the stiff ankle servo fights
        the ground (robots/README.md, "Why it falls on the ramps": with it off the
        robot falls from 0.25 deg on).
    carry_reference : bool
        When the support frame moves (origin or pitch), re-express the CoM reference,
        written in the old frame, in the new one (and report the change in
        ``frame_moved`` so that the closed loop moves its model state and observer with
        it).  Off by default (the earlier behaviour: the plan coordinates jump by about
        ``h * dtheta``, 14 mm for a 3 deg change of pitch); measured effect in
        robots/README.md.
    ridge : bool
        After any touch-down (not only an uneven one), in the ``flatten_window``, a sole
        whose contact points all lie on one line across it (x range below
        ``ridge_width``) away from its heel and toe rests on a ridge (a convex kink of
        the ground, e.g. the top of a ramp): its target turns at ``flatten_rate`` about
        that line, the longer part of the sole down, until the points spread.  Off by
        default; measured effect in robots/README.md.
    ridge_width : float
        Largest x range of the contact points of a sole on a ridge, m.
    ridge_side : str
        Which part of a sole on a ridge goes down: ``"longer"`` (the longer part) or
        ``"capture"`` (the part towards the measured capture point ``x_c + xdot_c /
        eta`` of the whole body, where the ZMP has to go).
    ridge_stance : bool
        Judge the ridge through the whole stance, not only in the ``flatten_window``
        after the touch-down.
    """

    touchdown_force: float = 3.0
    landed_force: float = 0.5
    clearance: float = 0.0
    descent_wait: float = 0.06
    descent_acceleration: float = 1.0
    edge_margin: float = 0.02
    edge_ticks: int = 1
    flatten_rate: float = 0.8
    flatten_window: float = 0.2
    settle: bool = True
    carry_reference: bool = False
    ridge: bool = False
    ridge_width: float = 0.005
    ridge_side: str = "longer"
    ridge_stance: bool = False

    def __post_init__(self) -> None:
        if self.ridge_side not in ("longer", "capture"):
            raise ParameterError(f"ridge_side must be 'longer' or 'capture', "
                                 f"got {self.ridge_side!r}")


class BlindWalker(DartWalker):
    """The NAO walking a flat plan on an unknown terrain (see the module docstring).

    Parameters are those of :class:`~ismpc_edu.dart.walker.DartWalker` (the ``plan`` must
    be flat) plus ``blind`` (:class:`BlindOptions`).  The terrain is given to build the
    world and to the fall detector only.
    """

    def __init__(self, plan, *args, blind: BlindOptions | None = None, **kwargs) -> None:
        super().__init__(plan, *args, **kwargs)
        self.blind = blind or BlindOptions()
        self._sole = {"L": self.skel.getBodyNode("l_sole"),
                      "R": self.skel.getBodyNode("r_sole")}
        # stance targets (world poses) of the feet on the ground, from their measured poses
        # the robot stands on its initial footsteps (the only terrain it is told about)
        self._stance = {"L": plan.left_start.pose, "R": plan.right_start.pose}
        self._landed = {"L": True, "R": True}
        self._landed_at = {"L": -1e9, "R": -1e9}
        self._uneven = {"L": False, "R": False}
        self._seen = {"L": [np.inf, -np.inf, 0], "R": [np.inf, -np.inf, 0]}
        self._settled = {"L": True, "R": True}
        self._swing_traj: dict[int, SwingTrajectory] = {}
        self._swing_end: dict[int, Pose] = {}
        first = plan.steps[0].side if plan.steps else "L"
        self._support = "R" if first == "L" else "L"
        start = plan.right_start if self._support == "R" else plan.left_start
        o = self._stance[self._support].position
        self.frame = SupportFrame(o, np.array(start.position[:2], dtype=float),
                                  sole_pitch(self._stance[self._support].rotation))
        self._pitch_from = self.frame.pitch
        self._ds_t0 = 0.0
        self._ds_t1 = 0.0
        self.touchdowns: list[dict] = []
        #: (dx_c, dxdot_c) of the last frame move in plan coordinates (carry_reference)
        self.frame_moved: tuple[np.ndarray, np.ndarray] | None = None
        #: per sole, the stabilizer's stance offsets (``stabilizer.FootCommand``) or None
        self.foot_offsets: dict | None = None

    # ------------------------------------------------------------------ frame
    def _planned(self, side: str, step: int) -> np.ndarray:
        """Planned (x, y) of ``side``'s sole before step ``step`` lifts off."""
        left, right = self.plan.feet_before(step)
        f = left if side == "L" else right
        return np.array(f.position[:2], dtype=float)

    def _update_frame(self, t: float) -> None:
        ph = self.plan.phase(t)
        if ph.swing is not None:
            support = "R" if ph.swing == "L" else "L"
        elif ph.step >= 0:
            support = self.plan.steps[ph.step].side
        else:
            support = self._support
        if support != self._support and self._landed[support]:
            self._support = support
            step = ph.step + 1 if ph.swing is None else ph.step
            self.frame.origin = self._stance[support].position.copy()
            self.frame.anchor = self._planned(support, step)
            self._pitch_from = self.frame.pitch
            self._ds_t0, self._ds_t1 = t, min(ph.t1, t + self.plan.t_ds)
        # the pitch at which the support sole is held (set from its measured pose at
        # touch-down, turned by the ankle compliance): following the measured pitch tick
        # by tick would close a loop foot tilt -> frame -> CoM target -> ankle torque
        target = sole_pitch(self._stance[self._support].rotation)
        if t < self._ds_t1:
            a = (t - self._ds_t0) / max(self._ds_t1 - self._ds_t0, 1e-9)
            self.frame.pitch = self._pitch_from + a * (target - self._pitch_from)
        else:
            self.frame.pitch = target

    # ------------------------------------------------------------------ feet
    def _contacts_by_foot(self) -> dict[str, tuple[float, float, float, float]]:
        """Per sole, over the last tick: mean normal load (N), the x of its centre of
        pressure and the x range of its contact points in the sole frame (m)."""
        out = {"L": (0.0, 0.0, np.inf, -np.inf), "R": (0.0, 0.0, np.inf, -np.inf)}
        lp = self.sensor.last_points
        if lp is None:
            return out
        pts, frc = lp
        names = np.array(self.sensor.last_names)
        for side, name in (("L", "l_sole"), ("R", "r_sole")):
            sel = names == name
            if not sel.any():
                continue
            tf = self._sole[side].getWorldTransform()
            r, o = np.asarray(tf.rotation()), np.asarray(tf.translation())
            fz = frc[sel] @ r[:, 2]
            total = float(fz.sum())
            if total <= 1e-9:
                continue
            xs = (pts[sel] - o) @ r[:, 0]
            out[side] = (total / self.substeps, float(fz @ xs / total), float(xs.min()),
                         float(xs.max()))
        return out

    def _foot_target(self, side: str, t_ref: float, contacts) -> FootTarget:
        ph = self.plan.phase(t_ref)
        opt = self.blind
        if ph.swing == side:
            j = ph.step
            if j not in self._swing_traj:  # lift-off: plan the swing on the support plane
                self._landed[side] = False
                tgt = self.plan.steps[j]
                end = Pose(self.frame.to_world((tgt.position[0], tgt.position[1],
                                                opt.clearance)), self.frame.rotation)
                self._swing_traj[j] = SwingTrajectory(self._stance[side], end, ph.t0, ph.t1,
                                                      self.plan.swing_height)
            traj = self._swing_traj[j]
            tau = (t_ref - traj.t0) / (traj.t1 - traj.t0)
            if not self._landed[side]:
                s = traj.sample(t_ref)
                if tau > 0.5 and contacts[side][0] > opt.touchdown_force:  # early
                    self._touch_down(side, t_ref, Pose(s.position, s.rotation),
                                     uneven=tau < 1.0)
                else:
                    return FootTarget(s.position, s.rotation, s.velocity, s.angular_velocity)
        elif not self._landed[side]:  # late: go on down along the support normal
            st = self._stance_after_swing(side)
            n = self.frame.rotation[:, 2]
            late = max(t_ref - self._late_since(side) - opt.descent_wait, 0.0)
            a = opt.descent_acceleration
            pos = st.position - 0.5 * a * late**2 * n
            if contacts[side][0] > opt.landed_force:
                # the load came during the last tick: hold the pose commanded before it
                before = max(late - self.control_dt, 0.0)
                self._touch_down(side, t_ref,
                                 Pose(st.position - 0.5 * a * before**2 * n, st.rotation),
                                 uneven=late > 0.0)
            else:
                return FootTarget(pos, st.rotation, -a * late * n)
        return self._stance_target(side, contacts, t_ref)

    def _stance_after_swing(self, side: str) -> Pose:
        j = max(k for k, s in enumerate(self.plan.steps) if s.side == side
                and k in self._swing_traj)
        return self._swing_traj[j].end

    def _late_since(self, side: str) -> float:
        j = max(k for k, s in enumerate(self.plan.steps) if s.side == side
                and k in self._swing_traj)
        return self._swing_traj[j].t1

    def _touch_down(self, side: str, t: float, pose: Pose, uneven: bool = False) -> None:
        """The foot touched: it is held where it was commanded when the load came (the
        ankle compliance then turns it flat on the ground if it rests on an edge).

        Commanded, not measured: with rigid contacts and stiff servos, the two feet of a
        double support held at their measured heights (which include DART's contact
        penetration, tens of micrometres) fight for the load (measured: the load jumped
        from foot to foot and the tick-mean ZMP error in double support rose from 3 to
        35 mm RMS on flat ground)."""
        self._landed[side] = True
        self._landed_at[side] = float(t)
        self._uneven[side] = bool(uneven)
        self._seen[side] = [np.inf, -np.inf, 0]
        self._settled[side] = not self.blind.settle
        tf = self._sole[side].getWorldTransform()
        self._stance[side] = pose
        self.touchdowns.append({"t": round(float(t), 6), "side": side,
                                "position": np.array(tf.translation()),
                                "commanded": np.array(pose.position)})

    def _stance_target(self, side: str, contacts, t: float) -> FootTarget:
        """Hold the landed pose; after an uneven touch-down, in the ``flatten_window``,
        turn the pitch towards the ground while the sole rests on an edge.

        On an edge means: all the contact points seen since the last turn (every physics
        step of ``edge_ticks`` ticks or more) lie within ``edge_margin`` of the heel or
        of the toe.  (The centre of pressure of a tick is no evidence: a rigid sole on a
        plane is supported at one or two corners per physics step, which DART picks from
        step to step, heel and toe alike.)"""
        st = self._stance[side]
        fz, _, x0, x1 = contacts[side]
        opt = self.blind
        omega = np.zeros(3)
        seen = self._seen[side]
        if fz > 0.0:
            seen[0], seen[1], seen[2] = min(seen[0], x0), max(seen[1], x1), seen[2] + 1
        heel = SOLE_OFFSET_X - 0.5 * self.sole_length
        toe = SOLE_OFFSET_X + 0.5 * self.sole_length
        if (not self._settled[side] and fz > opt.touchdown_force
                and t - self._landed_at[side] < opt.flatten_window
                and x0 < heel + opt.edge_margin and x1 > toe - opt.edge_margin):
            # flat on the ground: hold the sole at its measured pitch (about its origin)
            self._settled[side] = True
            measured = sole_pitch(np.asarray(self._sole[side].getWorldTransform().rotation()))
            turn = exp_rot(st.rotation[:, 1] * (sole_pitch(st.rotation) - measured))
            self._stance[side] = st = Pose(st.position, turn @ st.rotation)
            return FootTarget(st.position, st.rotation)
        in_window = (opt.flatten_rate > 0.0 and seen[2] >= opt.edge_ticks
                     and t - self._landed_at[side] < opt.flatten_window)
        on_heel = seen[1] < heel + opt.edge_margin
        on_toe = seen[0] > toe - opt.edge_margin
        # a ridge is judged on this tick's points (a foot that first touched with a
        # wider patch may roll onto the ridge)
        ridge_time = opt.ridge_stance or (t - self._landed_at[side] < opt.flatten_window)
        on_ridge = (opt.ridge and ridge_time and opt.flatten_rate > 0.0 and fz > 0.0
                    and x1 - x0 < opt.ridge_width
                    and x0 > heel + opt.edge_margin and x1 < toe - opt.edge_margin)
        if on_ridge or (self._uneven[side] and in_window and (on_heel or on_toe)):
            if on_ridge:  # the longer part of the sole (or the capture point's) goes down
                line = 0.5 * (x0 + x1)
                if opt.ridge_side == "capture":
                    ahead = self._capture_point_in_sole(side) > line
                else:
                    ahead = line < SOLE_OFFSET_X
                sign = 1.0 if ahead else -1.0
            else:
                line = heel if on_heel else toe
                sign = 1.0 if on_heel else -1.0
            # turn about the edge it rests on (heel: toe down, toe: heel down)
            dtheta = sign * opt.flatten_rate * self.control_dt
            axis = st.rotation[:, 1]
            turn = exp_rot(axis * dtheta)
            edge = st.position + st.rotation[:, 0] * line
            self._stance[side] = st = Pose(edge + turn @ (st.position - edge),
                                           turn @ st.rotation)
            omega = axis * sign * opt.flatten_rate
            self._seen[side] = [np.inf, -np.inf, 0]
        return FootTarget(st.position, st.rotation, angular_velocity=omega)

    def _capture_point_in_sole(self, side: str) -> float:
        """x of the measured capture point ``c + cdot / eta`` in ``side``'s sole frame."""
        tf = self._sole[side].getWorldTransform()
        r, o = np.asarray(tf.rotation()), np.asarray(tf.translation())
        eta = np.sqrt(self.physics.gravity / self.height)
        xu = np.asarray(self.skel.getCOM()) + np.asarray(self.skel.getCOMLinearVelocity()) / eta
        return float((xu - o) @ r[:, 0])

    @property
    def sole_length(self) -> float:
        return 0.14

    # ------------------------------------------------------------------ tick
    def tick(self, com_xy, com_vxy, external_force=None, com_z=None, com_vz=0.0,
             pushes=()) -> WalkerTick:
        """One control period with the CoM reference in plan coordinates (see
        :meth:`DartWalker.tick`); the returned measurements are in the world frame, use
        :meth:`in_plan` for the controller's frame."""
        t = self.time
        t_ref = t + self.control_dt if self.controller.mode == "ramp" else t
        old = SupportFrame(self.frame.origin.copy(), self.frame.anchor.copy(),
                           self.frame.pitch)
        self._update_frame(t)
        self.frame_moved = None
        f = self.frame
        if self.blind.carry_reference and (f.pitch != old.pitch or np.any(f.origin != old.origin)
                or np.any(f.anchor != old.anchor)):
            # the reference was written in the old frame: the same point in the new one
            h = self.height if com_z is None else com_z
            p = f.to_plan(old.to_world((float(com_xy[0]), float(com_xy[1]), h)))
            v = f.vector_to_plan(old.vector_to_world((float(com_vxy[0]),
                                                      float(com_vxy[1]), com_vz)))
            self.frame_moved = (p[:2] - np.asarray(com_xy[:2], dtype=float),
                                v[:2] - np.asarray(com_vxy[:2], dtype=float))
            com_xy, com_vxy = p[:2], v[:2]
        contacts = self._contacts_by_foot()
        left = self._foot_target("L", t_ref, contacts)
        right = self._foot_target("R", t_ref, contacts)
        if self.foot_offsets is not None:
            left = self._offset_target("L", t_ref, left)
            right = self._offset_target("R", t_ref, right)
        h = self.height if com_z is None else com_z
        com = self.frame.to_world((float(com_xy[0]), float(com_xy[1]), h))
        vel = self.frame.vector_to_world((float(com_vxy[0]), float(com_vxy[1]), com_vz))
        target = WholeBodyTarget(com, vel, left, right)
        return self._advance(target, external_force, pushes)

    def in_stance(self, side: str, t: float | None = None) -> bool:
        """``side`` is a landed foot that is not swinging at ``t`` (default: now)."""
        t = self.time if t is None else t
        return self._landed[side] and self.plan.phase(t).swing != side

    def _offset_target(self, side: str, t_ref: float, target: FootTarget) -> FootTarget:
        """A stance target turned and lifted by the stabilizer's foot offsets."""
        fc = self.foot_offsets.get(side)
        if fc is None or not self.in_stance(side, t_ref):
            return target
        r = np.asarray(target.rotation)
        tilt = np.array([fc.tilt[0], fc.tilt[1], 0.0])
        rot = r @ exp_rot(tilt)
        pos = np.asarray(target.position, dtype=float) + np.array([0.0, 0.0, fc.height])
        omega = np.asarray(target.angular_velocity, dtype=float) + r @ np.array(
            [fc.tilt_rate[0], fc.tilt_rate[1], 0.0])
        vel = np.asarray(target.velocity, dtype=float) + np.array([0.0, 0.0, fc.height_rate])
        return FootTarget(pos, rot, vel, omega, target.feedback)

    def in_plan(self, tick: WalkerTick) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """CoM, CoM velocity and ZMP of ``tick`` in plan coordinates (support frame).

        The ZMP is that of the mean contact wrench on the plane of the support sole."""
        f = self.frame
        com = f.to_plan(tick.com)
        vel = f.vector_to_plan(tick.com_velocity)
        zmp = None
        if tick.zmp_points is not None:
            pts, frc = tick.zmp_points
            from ismpc_edu.dart.measure import zmp_from_forces

            r = f.rotation
            z = zmp_from_forces((pts - f.origin) @ r, frc @ r, z0=0.0)
            if z is not None:
                z[:2] += f.anchor
                zmp = z
        return com, vel, zmp
