"""What the LIP leaves out, measured on the robot: the whole-body correction of Eq. (9).

The LIP (1) is a point mass at constant height with no angular momentum about the CoM.
On the full-body NAO the exact CoM dynamics follow from Newton and Euler about the CoM,
with the contact wrench reduced to the ZMP ``p`` on the plane of the support sole (the
frame of :mod:`ismpc_edu.dart.frame`: x along the sole, z normal to it, CoM at height
``c_z`` above it, normal contact force ``F_n``, centroidal angular momentum ``L``)::

    m c_ddot = F_contact + m g + F_ext,
    L_dot    = (p - c) x F_contact + M_n n          (M_n: the free moment about the normal)

whose horizontal rows give, per axis (``w`` the external acceleration: the push ``F_ext /
m`` and gravity along the sole ``-g sin(theta)``)::

    x_c_ddot = F_n / (m c_z) (x_c - x_z) - L_dot_y / (m c_z) + w_x
    y_c_ddot = F_n / (m c_z) (y_c - y_z) + L_dot_x / (m c_z) + w_y

The LIP (9) writes the same with ``eta^2`` for ``F_n / (m c_z)`` and no ``L_dot``; the
difference is :func:`lip_residual`, the acceleration the LIP leaves out::

    a_x = (F_n / (m c_z) - eta^2) (x_c - x_z) - L_dot_y / (m c_z)
    a_y = (F_n / (m c_z) - eta^2) (y_c - y_z) + L_dot_x / (m c_z)

Fed to the observer as a known input (:meth:`ismpc_edu.sim.state_observer.StateObserver.update`,
``acceleration``), it leaves the disturbance estimate with the external part only.  On the
DART NAO walking the ramps the ``L_dot`` term is the swing leg's reaction, which moves the
LIP-sense disturbance by about +-0.7 m/s^2 (std) at each step, against a slope's
``g sin(1.6 deg) = 0.27 m/s^2`` (robots/README.md, "Observer options on the ramps").

What a real NAO measures for it: ``F_n`` with the sole's force-sensing resistors, ``c_z``
and ``L`` from the joint encoders, the IMU and the mass model (``L = A_G(q) qdot``, the
centroidal momentum matrix).  :class:`MomentumSensor` reads ``L`` from DART's mass
matrix; the noise is added by :class:`~ismpc_edu.dart.sensing.NoisySensors`.  A push
applied away from the CoM adds its moment to ``L_dot``, which this correction then
counts as part of ``w``: ``w_hat`` estimates ``(F / m) (1 + h / c_z)`` for a horizontal
force ``F`` acting ``h`` above the CoM.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MomentumSensor", "lip_residual"]


class MomentumSensor:
    """Centroidal angular momentum ``L`` of a floating-base skeleton (world frame).

    The floating-base rows of the joint-space mass matrix give the whole body's spatial
    momentum in the root body's frame, ``S^T h = M[:6] qdot`` (``S``: the root joint's
    relative Jacobian); moved to the CoM, ``L = R h_ang + (o - c) x R h_lin``.  One mass
    matrix per call (about 0.15 ms for the NAO, against about 1 ms summing the 32 bodies
    in Python).
    """

    def __init__(self, skel) -> None:
        self.skel = skel
        self._root = skel.getRootBodyNode()
        self._joint = skel.getRootJoint()

    def angular_momentum(self) -> np.ndarray:
        """``L`` about the whole-body CoM, world frame, kg m^2/s (3,)."""
        skel = self.skel
        mass_rows = np.asarray(skel.getMassMatrix())[:6]
        s = np.asarray(self._joint.getRelativeJacobian())
        h = np.linalg.solve(s.T, mass_rows @ np.asarray(skel.getVelocities()))
        tf = self._root.getWorldTransform()
        r = np.asarray(tf.rotation())
        lever = np.asarray(tf.translation()) - np.asarray(skel.getCOM())
        return r @ h[:3] + np.cross(lever, r @ h[3:])


def lip_residual(com: np.ndarray, zmp: np.ndarray, normal_force: float,
                 angular_momentum_rate: np.ndarray, mass: float, eta: float) -> np.ndarray:
    """The CoM acceleration (x, y) the LIP (9) leaves out (module docstring), in the
    support-sole frame.

    Parameters
    ----------
    com : (3,) array
        CoM in the support-sole frame (``com[2]``: height above the sole plane), m.
    zmp : (2,) or (3,) array
        ZMP on the sole plane, m.
    normal_force : float
        Contact force normal to the sole plane, N.
    angular_momentum_rate : (3,) array
        ``L_dot`` about the CoM in the support-sole frame, N m.
    mass : float
        Total mass, kg.
    eta : float
        The LIP's ``sqrt(g / z_c)``.

    Returns
    -------
    (2,) ndarray
        ``(a_x, a_y)``, m/s^2.
    """
    c = np.asarray(com, dtype=float)
    p = np.asarray(zmp, dtype=float)
    dl = np.asarray(angular_momentum_rate, dtype=float)
    mz = mass * float(c[2])
    gain = float(normal_force) / mz - eta**2
    return np.array([gain * (c[0] - p[0]) - dl[1] / mz,
                     gain * (c[1] - p[1]) + dl[0] / mz])
