"""Loading the NAO model into DART and putting it in a standing posture.

The model file is ``robots/nao/nao.urdf`` (see ``robots/README.md``).  It is found relative to
this package, which works both from the repository and from an editable install; if the file
is not there (a plain wheel install ships only the package), the same URDF text is generated
in memory from :mod:`ismpc_edu.dart.nao_description`, so :func:`load_nao` always works.

DART's URDF loader gives the root link (``torso``) a floating ``FreeJoint``: the generalised
coordinates are the 6 base coordinates (rotation vector, then translation, of the torso
frame) followed by the 12 leg joints.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import dartpy as dart
import numpy as np

from ismpc_edu.dart.geometry import rot_y, rotation_error
from ismpc_edu.dart.nao_description import LEG_JOINTS, nao_urdf

__all__ = [
    "NAO_URDF",
    "find_nao_urdf",
    "load_nao",
    "StandingPosture",
    "set_standing_posture",
    "leg_dof_indices",
    "set_leg_actuators",
]

#: Path of the committed model file in the repository (it may be missing in a wheel install).
NAO_URDF: Path = Path(__file__).resolve().parents[2] / "robots" / "nao" / "nao.urdf"
_ENV = "ISMPC_EDU_NAO_URDF"


def find_nao_urdf() -> Path | None:
    """Locate the NAO URDF file.

    Returns
    -------
    pathlib.Path or None
        ``$ISMPC_EDU_NAO_URDF`` if set, else :data:`NAO_URDF` if it exists, else ``None``.
    """
    env = os.environ.get(_ENV)
    if env:
        return Path(env)
    return NAO_URDF if NAO_URDF.is_file() else None


def load_nao(path: str | os.PathLike[str] | None = None,
             name: str = "nao") -> dart.dynamics.Skeleton:
    """Load the NAO H25 V4 model as a DART skeleton with a floating base.

    Parameters
    ----------
    path : path-like, optional
        A URDF file to load instead of the packaged NAO model.
    name : str
        Skeleton name (useful when several robots share a world).

    Returns
    -------
    dartpy.dynamics.Skeleton
        18 DoF: FreeJoint of the torso (6) + 12 leg joints.  All DoF start at zero
        (straight legs, soles 0.333 m under the torso frame).
    """
    loader = dart.utils.DartLoader()
    p = Path(path) if path is not None else find_nao_urdf()
    if p is not None:
        skel = loader.parseSkeleton(str(p.resolve()))
        if skel is None:
            raise RuntimeError(f"DART could not parse {p}")
    else:
        skel = loader.parseSkeletonString(nao_urdf(name), dart.common.Uri(""))
    skel.setName(name)
    return skel


def leg_dof_indices(skel: dart.dynamics.Skeleton) -> np.ndarray:
    """Skeleton DoF indices of the 12 leg joints, in :data:`LEG_JOINTS` order."""
    return np.array([skel.getJoint(n).getIndexInSkeleton(0) for n in LEG_JOINTS], dtype=int)


def set_leg_actuators(skel: dart.dynamics.Skeleton,
                      actuator: dart.dynamics.ActuatorType = dart.dynamics.ActuatorType.SERVO
                      ) -> None:
    """Set the actuator type of the 12 leg joints (default: SERVO, i.e. velocity commands
    enforced by a constraint within the joint's effort limits)."""
    for n in LEG_JOINTS:
        skel.getJoint(n).setActuatorType(actuator)


@dataclass(frozen=True)
class StandingPosture:
    """A double-support standing posture.

    Attributes
    ----------
    com_height : float
        CoM height above the (flat) ground, m.
    foot_separation : float
        Lateral distance between the sole frame origins, m (0.10 m = hip width).
    com_x : float
        CoM x position relative to the sole frame origins (the ankle projection), m.
    torso_pitch : float
        Torso pitch, rad (0 = upright).
    """

    com_height: float = 0.26
    foot_separation: float = 0.10
    com_x: float = 0.0
    torso_pitch: float = 0.0


def set_standing_posture(skel: dart.dynamics.Skeleton,
                         posture: StandingPosture | None = None,
                         ground_height: float = 0.0,
                         max_iter: int = 200,
                         tol: float = 1e-14) -> float:
    """Put the robot in a bent-knee double-support posture, soles flat on the ground.

    Solves a position-level inverse kinematics problem (Gauss-Newton on the stacked
    Jacobians): both soles flat at ``z = ground_height``, at ``(0, +-foot_separation/2)``
    (world frame), torso at ``torso_pitch``, CoM at ``(com_x, 0, ground_height + com_height)``.
    Velocities are zeroed.

    Parameters
    ----------
    skel : dartpy.dynamics.Skeleton
        The NAO skeleton (modified in place).
    posture : StandingPosture, optional
        The wanted posture; defaults to ``StandingPosture()``.
    ground_height : float
        Height of the ground under the feet.
    max_iter, tol : int, float
        Iteration budget and squared-error tolerance.

    Returns
    -------
    float
        Final task error norm (m / rad); a value above 1e-6 means the posture is not
        reachable (e.g. a CoM height above the straight-leg height).
    """
    pst = posture or StandingPosture()
    lsole, rsole, torso = (skel.getBodyNode(n) for n in ("l_sole", "r_sole", "torso"))
    # Start from a bent-knee guess (straight legs are a singular configuration).
    q = np.zeros(skel.getNumDofs())
    q[5] = ground_height + 0.30
    for side in "LR":
        for jn, val in (("HipPitch", -0.45), ("KneePitch", 0.9), ("AnklePitch", -0.45)):
            q[skel.getJoint(side + jn).getIndexInSkeleton(0)] = val
    skel.setPositions(q)
    lo, hi = skel.getPositionLowerLimits(), skel.getPositionUpperLimits()
    half = pst.foot_separation / 2.0
    targets = [
        (lsole, np.array([0.0, half, ground_height]), np.eye(3)),
        (rsole, np.array([0.0, -half, ground_height]), np.eye(3)),
    ]
    r_torso = rot_y(pst.torso_pitch)
    com_des = np.array([pst.com_x, 0.0, ground_height + pst.com_height])
    err_norm = np.inf
    for _ in range(max_iter):
        rows, errs = [], []
        for bn, p_des, r_des in targets:
            tf = bn.getWorldTransform()
            rows.append(skel.getWorldJacobian(bn))
            errs.append(np.concatenate([rotation_error(r_des, tf.rotation()),
                                        p_des - tf.translation()]))
        rows.append(skel.getAngularJacobian(torso))
        errs.append(rotation_error(r_torso, torso.getWorldTransform().rotation()))
        rows.append(skel.getCOMLinearJacobian())
        errs.append(com_des - skel.getCOM())
        jac = np.vstack(rows)
        err = np.concatenate(errs)
        err_norm = float(np.linalg.norm(err))
        if err_norm**2 < tol:
            break
        dq = np.linalg.lstsq(jac, err, rcond=None)[0]
        step = float(np.max(np.abs(dq)))
        if step > 0.2:  # keep Gauss-Newton steps small: no wrapping through full turns
            dq *= 0.2 / step
        # The FreeJoint lives on SE(3): integrate the velocity instead of adding to q.
        skel.setVelocities(dq)
        skel.integratePositions(1.0)
        skel.setPositions(np.clip(skel.getPositions(), lo, hi))
    skel.setVelocities(np.zeros(skel.getNumDofs()))
    return err_norm
