"""The NAO H25 V4.0 figures and the URDF writer for the project's own primitive-shape model.

Everything numeric in the model lives here, as plain tables that students can read. The
figures are the published NAO H25 V4.0 kinematic and mass figures (see ``robots/README.md``
for the sources). :func:`nao_urdf` turns them into a URDF string; the committed file
``robots/nao/nao.urdf`` is that string written by ``robots/nao/build_urdf.py`` (a test keeps
the two identical).

Modelling choices (also listed in ``robots/README.md``)
-------------------------------------------------------
* Legs: the 12 revolute leg joints of NAO, each with its figure's axis, offset, position,
  velocity and effort limits.  ``RHipYawPitch`` is kept as an independent joint (on the real
  robot one motor drives both hip yaw-pitch joints); the whole-body controller keeps both at
  the same value through the task (straight walking with constant foot yaw), see
  ``robots/README.md``.
* Head and arms: fixed joints frozen in a rest posture (arms down), their links keep the
  real masses, CoMs and inertias so the whole-body CoM is right.
* Frames (soles, gaze, IMU, grippers) get a tiny mass (1e-6 kg) and inertia: DART's URDF
  loader would otherwise give them 1 kg each.
* Geometry: boxes, cylinders and spheres only.  Contact geometry: one flat box per sole
  (0.14 x 0.078 x 0.007 m, centre 0.02 m in front of the ankle axis, bottom face on the sole
  frame).  No other link collides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = [
    "FRAME_MASS",
    "LINKS",
    "MOVING_JOINTS",
    "FIXED_POSTURE",
    "SOLE_SIZE",
    "SOLE_OFFSET_X",
    "ANKLE_TO_SOLE",
    "THIGH_LENGTH",
    "TIBIA_LENGTH",
    "HIP_OFFSET_Y",
    "HIP_OFFSET_Z",
    "LEG_JOINTS",
    "nao_urdf",
    "total_mass",
]

# ---------------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------------

THIGH_LENGTH = 0.100
TIBIA_LENGTH = 0.1029
ANKLE_TO_SOLE = 0.04511
HIP_OFFSET_Y = 0.050
HIP_OFFSET_Z = -0.085
SOLE_SIZE = (0.14, 0.078, 0.007)
SOLE_OFFSET_X = 0.02
FRAME_MASS = 1e-6
_FRAME_INERTIA = 1e-9


@dataclass(frozen=True)
class LinkFigure:
    """Mass (kg), CoM in the link frame (m), inertia about the CoM in link axes (kg m^2).

    ``inertia`` is ``(ixx, iyy, izz, ixy, ixz, iyz)``.
    """

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]


LINKS: dict[str, LinkFigure] = {
    "Neck": LinkFigure(0.06442, (-1e-05, 0, -0.02742),
                       (2.65584e-05, 2.75654e-05, 5.53372e-06, 1.57e-09, 0, -5.295e-08)),
    "Head": LinkFigure(0.60533, (-0.00112, 0, 0.05258),
                       (0.000957766, 0.000816836, 0.000984976, 8.78814e-06, 5.33702e-06,
                        -2.99579e-05)),
    "LPelvis": LinkFigure(0.06981, (-0.00781, -0.01114, 0.02661),
                          (2.3407e-05, 4.76355e-05, 4.97021e-05, 1.07922e-06, -1.76003e-06,
                           2.76058e-06)),
    "LHip": LinkFigure(0.13053, (-0.01549, 0.00029, -0.00515),
                       (2.41106e-05, 6.34892e-05, 5.67694e-05, -6.08684e-07, 6.33119e-06,
                        -1.99137e-07)),
    "LThigh": LinkFigure(0.38968, (0.00138, 0.00221, -0.05373),
                         (0.000509844, 0.000465358, 0.000301098, 2.11296e-06, 5.64129e-05,
                          -7.91029e-06)),
    "LTibia": LinkFigure(0.29142, (0.00453, 0.00225, -0.04936),
                         (0.000470586, 0.000412654, 0.000185772, 3.60392e-06, -2.86648e-05,
                          7.13013e-06)),
    "LAnklePitch": LinkFigure(0.13416, (0.00045, 0.00029, 0.00685),
                              (3.22034e-05, 6.7943e-05, 5.48269e-05, -8.83212e-09, 4.27549e-06,
                               2.84849e-07)),
    "l_ankle": LinkFigure(0.16184, (0.02542, 0.0033, -0.03239),
                          (9.78911e-05, 0.000369977, 0.000419417, 7.88039e-06, 6.1279e-06,
                           1.44233e-06)),
    "RPelvis": LinkFigure(0.06981, (-0.00781, 0.01114, 0.02661),
                          (3.18766e-05, 5.18361e-05, 5.39657e-05, -1.07152e-06, -1.77295e-06,
                           -7.00664e-06)),
    "RHip": LinkFigure(0.13053, (-0.01549, -0.00029, -0.00515),
                       (2.41136e-05, 6.34886e-05, 5.6773e-05, 5.67164e-07, 6.30461e-06,
                        1.97457e-07)),
    "RThigh": LinkFigure(0.38968, (0.00138, -0.00221, -0.05373),
                         (0.000510607, 0.0004665, 0.000301333, -2.02799e-06, 5.69893e-05,
                          7.09563e-06)),
    "RTibia": LinkFigure(0.29142, (0.00453, -0.00225, -0.04936),
                         (0.000471336, 0.00041228, 0.000183997, -3.8668e-06, -3.71648e-05,
                          -6.11093e-06)),
    "RAnklePitch": LinkFigure(0.13416, (0.00045, -0.00029, 0.00685),
                              (3.22017e-05, 6.79885e-05, 5.48747e-05, 4.68321e-08, 4.28821e-06,
                               -2.71089e-07)),
    "r_ankle": LinkFigure(0.16184, (0.02542, -0.0033, -0.03239),
                          (9.77513e-05, 0.000369108, 0.000418695, -7.70106e-06, 5.88169e-06,
                           -1.55058e-06)),
    "torso": LinkFigure(1.04956, (-0.00413, 0, 0.04342),
                        (0.00308361, 0.0028835, 0.0015924, 1.43116e-05, -3.30211e-05,
                         -2.70793e-05)),
    "LShoulder": LinkFigure(0.07504, (-0.00165, -0.02663, 0.00014),
                            (3.10677e-05, 1.39498e-05, 3.30001e-05, 1.2692e-06, 6.04576e-09,
                             -2.99484e-07)),
    "LBicep": LinkFigure(0.15777, (0.02455, 0.00563, 0.0033),
                         (8.7181e-05, 0.000274712, 0.000241812, -2.53381e-05, -1.4213e-05,
                          4.71439e-07)),
    "LElbow": LinkFigure(0.06483, (-0.02744, 0, -0.00014),
                         (5.59588e-06, 2.66179e-05, 2.76294e-05, 4.21e-09, 2.92241e-07,
                          -1.84e-09)),
    "LForeArm": LinkFigure(0.07761, (0.02556, 0.00281, 0.00076),
                           (2.46746e-05, 3.83837e-05, 3.59708e-05, 3.23152e-06, 1.58221e-06,
                            1.39194e-07)),
    "l_wrist": LinkFigure(0.18533, (0.03434, -0.00088, 0.00308),
                          (6.86477e-05, 0.000135756, 0.000133228, 1.15465e-07, -2.87254e-06,
                           2.67539e-06)),
    "RShoulder": LinkFigure(0.07504, (-0.00165, 0.02663, 0.00014),
                            (3.10677e-05, 1.39498e-05, 3.30001e-05, -1.2692e-06, 6.04576e-09,
                             2.99484e-07)),
    "RBicep": LinkFigure(0.15777, (0.02455, -0.00563, 0.0033),
                         (0.000103401, 0.00027077, 0.000254529, 5.48849e-05, -1.32643e-05,
                          9.16707e-06)),
    "RElbow": LinkFigure(0.06483, (-0.02744, 0, -0.00014),
                         (5.59588e-06, 2.66179e-05, 2.76294e-05, 4.21e-09, 2.92241e-07,
                          -1.84e-09)),
    "RForeArm": LinkFigure(0.07761, (0.02556, -0.00281, 0.00076),
                           (2.47331e-05, 3.84719e-05, 3.59319e-05, -3.2418e-06, 9.06451e-07,
                            -1.38804e-07)),
    "r_wrist": LinkFigure(0.18533, (0.03434, 0.00088, 0.00308),
                          (6.86477e-05, 0.000135756, 0.000133228, 1.13165e-05, -2.87254e-06,
                           3.68003e-06)),
}


@dataclass(frozen=True)
class JointFigure:
    """One joint of the figures: child frame origin in the parent frame, axis, limits."""

    name: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    axis: tuple[float, float, float] | None = None
    lower: float = 0.0
    upper: float = 0.0
    effort: float = 0.0
    velocity: float = 0.0


_S2 = 0.707106
#: Revolute joints (the real robot's joints).  Leg joints stay revolute in the model; head and
#: arm joints are frozen at :data:`FIXED_POSTURE`.
MOVING_JOINTS: list[JointFigure] = [
    JointFigure("HeadYaw", "torso", "Neck", (0, 0, 0.1265), (0, 0, 1),
                -2.08567, 2.08567, 1.547, 8.26797),
    JointFigure("HeadPitch", "Neck", "Head", (0, 0, 0), (0, 1, 0),
                -0.671952, 0.514872, 1.532, 7.19407),
    JointFigure("LHipYawPitch", "torso", "LPelvis", (0, HIP_OFFSET_Y, HIP_OFFSET_Z),
                (0, _S2, -_S2), -1.14529, 0.740718, 3.348, 4.16174),
    JointFigure("LHipRoll", "LPelvis", "LHip", (0, 0, 0), (1, 0, 0),
                -0.379435, 0.79046, 3.348, 4.16174),
    JointFigure("LHipPitch", "LHip", "LThigh", (0, 0, 0), (0, 1, 0),
                -1.53589, 0.48398, 3.023, 6.40239),
    JointFigure("LKneePitch", "LThigh", "LTibia", (0, 0, -THIGH_LENGTH), (0, 1, 0),
                -0.0923279, 2.11255, 3.023, 6.40239),
    JointFigure("LAnklePitch", "LTibia", "LAnklePitch", (0, 0, -TIBIA_LENGTH), (0, 1, 0),
                -1.18944, 0.922581, 3.023, 6.40239),
    JointFigure("LAnkleRoll", "LAnklePitch", "l_ankle", (0, 0, 0), (1, 0, 0),
                -0.397761, 0.768992, 3.348, 4.16174),
    JointFigure("RHipYawPitch", "torso", "RPelvis", (0, -HIP_OFFSET_Y, HIP_OFFSET_Z),
                (0, _S2, _S2), -1.14529, 0.740718, 3.348, 4.16174),
    JointFigure("RHipRoll", "RPelvis", "RHip", (0, 0, 0), (1, 0, 0),
                -0.79046, 0.379435, 3.348, 4.16174),
    JointFigure("RHipPitch", "RHip", "RThigh", (0, 0, 0), (0, 1, 0),
                -1.53589, 0.48398, 3.0226, 6.40239),
    JointFigure("RKneePitch", "RThigh", "RTibia", (0, 0, -THIGH_LENGTH), (0, 1, 0),
                -0.0923279, 2.11255, 3.0226, 6.40239),
    JointFigure("RAnklePitch", "RTibia", "RAnklePitch", (0, 0, -TIBIA_LENGTH), (0, 1, 0),
                -1.1863, 0.932006, 3.0226, 6.40239),
    JointFigure("RAnkleRoll", "RAnklePitch", "r_ankle", (0, 0, 0), (1, 0, 0),
                -0.768992, 0.397761, 3.348, 4.16174),
    JointFigure("LShoulderPitch", "torso", "LShoulder", (0, 0.098, 0.1), (0, 1, 0),
                -2.08567, 2.08567, 1.329, 8.26797),
    JointFigure("LShoulderRoll", "LShoulder", "LBicep", (0, 0, 0), (0, 0, 1),
                -0.314159, 1.32645, 1.7835, 7.19407),
    JointFigure("LElbowYaw", "LBicep", "LElbow", (0.105, 0.015, 0), (1, 0, 0),
                -2.08567, 2.08567, 1.547, 8.26797),
    JointFigure("LElbowRoll", "LElbow", "LForeArm", (0, 0, 0), (0, 0, 1),
                -1.54462, -0.0349066, 1.532, 7.19407),
    JointFigure("LWristYaw", "LForeArm", "l_wrist", (0.05595, 0, 0), (1, 0, 0),
                -1.82387, 1.82387, 0.4075, 24.6229),
    JointFigure("RShoulderPitch", "torso", "RShoulder", (0, -0.098, 0.1), (0, 1, 0),
                -2.08567, 2.08567, 1.329, 8.26797),
    JointFigure("RShoulderRoll", "RShoulder", "RBicep", (0, 0, 0), (0, 0, 1),
                -1.32645, 0.314159, 1.783, 7.19407),
    JointFigure("RElbowYaw", "RBicep", "RElbow", (0.105, -0.015, 0), (1, 0, 0),
                -2.08567, 2.08567, 1.547, 8.26797),
    JointFigure("RElbowRoll", "RElbow", "RForeArm", (0, 0, 0), (0, 0, 1),
                0.0349066, 1.54462, 1.532, 7.19407),
    JointFigure("RWristYaw", "RForeArm", "r_wrist", (0.05595, 0, 0), (1, 0, 0),
                -1.82387, 1.82387, 0.4075, 24.6229),
]

#: Frames: fixed joints to tiny-mass links.  The hand joint (LHand/RHand, a gripper opening)
#: is frozen closed; fingers (2e-6 kg each) are not modelled.
FRAME_JOINTS: list[JointFigure] = [
    JointFigure("gaze_joint", "Head", "gaze", (0.05871, 0, 0.06364)),
    JointFigure("LLeg_effector_fixedjoint", "l_ankle", "l_sole", (0, 0, -ANKLE_TO_SOLE)),
    JointFigure("RLeg_effector_fixedjoint", "r_ankle", "r_sole", (0, 0, -ANKLE_TO_SOLE)),
    JointFigure("LHand", "l_wrist", "l_gripper", (0.05775, 0, -0.01231)),
    JointFigure("RHand", "r_wrist", "r_gripper", (0.05775, 0, -0.01213)),
    JointFigure("Accelerometer_sensor_fixedjoint", "torso", "ImuTorsoAccelerometer_frame",
                (-0.008, 0.00606, 0.027)),
    JointFigure("Gyrometer_sensor_fixedjoint", "torso", "ImuTorsoGyrometer_frame",
                (-0.008, 0.006, 0.029)),
]

#: The 12 leg joints, in the order used by the kinematic controller.
LEG_JOINTS: tuple[str, ...] = tuple(j.name for j in MOVING_JOINTS if "Hip" in j.name
                                    or "Knee" in j.name or "Ankle" in j.name)

#: Rest posture (rad) in which head and arm joints are frozen: arms hanging down along the
#: body, elbows slightly bent, as in NAO's usual rest pose.
FIXED_POSTURE: dict[str, float] = {
    "HeadYaw": 0.0,
    "HeadPitch": 0.0,
    "LShoulderPitch": 1.50,
    "LShoulderRoll": 0.15,
    "LElbowYaw": -1.20,
    "LElbowRoll": -0.40,
    "LWristYaw": 0.0,
    "RShoulderPitch": 1.50,
    "RShoulderRoll": -0.15,
    "RElbowYaw": 1.20,
    "RElbowRoll": 0.40,
    "RWristYaw": 0.0,
}

# ---------------------------------------------------------------------------------------------
# Appearance (primitive shapes only)
# ---------------------------------------------------------------------------------------------

COLOURS: dict[str, tuple[float, float, float, float]] = {
    "white": (0.94, 0.94, 0.92, 1.0),
    "grey": (0.45, 0.47, 0.50, 1.0),
    "dark": (0.18, 0.19, 0.21, 1.0),
    "orange": (0.96, 0.52, 0.10, 1.0),
    "blue": (0.15, 0.45, 0.85, 1.0),
}


@dataclass(frozen=True)
class Visual:
    """A primitive visual: ``kind`` is ``box`` (size), ``cylinder`` (radius, length, along
    the local z after ``rpy``) or ``sphere`` (radius)."""

    kind: str
    dims: tuple[float, ...]
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    colour: str = "white"


_ALONG_X = (0.0, math.pi / 2, 0.0)
_ALONG_Y = (math.pi / 2, 0.0, 0.0)


def _mirror(vs: list[Visual]) -> list[Visual]:
    return [Visual(v.kind, v.dims, (v.xyz[0], -v.xyz[1], v.xyz[2]), v.rpy, v.colour) for v in vs]


def _visuals() -> dict[str, list[Visual]]:
    sx, sy, sz = SOLE_SIZE
    left: dict[str, list[Visual]] = {
        "LPelvis": [Visual("sphere", (0.018,), (0, 0, 0), colour="grey")],
        "LHip": [Visual("cylinder", (0.022, 0.05), (0, 0, 0), _ALONG_X, "grey")],
        "LThigh": [
            Visual("box", (0.062, 0.060, 0.080), (0.004, 0, -0.050)),
            Visual("box", (0.010, 0.036, 0.050), (0.036, 0, -0.052), colour="orange"),
            Visual("cylinder", (0.021, 0.056), (0, 0, -THIGH_LENGTH), _ALONG_Y, "grey"),
        ],
        "LTibia": [
            Visual("box", (0.056, 0.054, 0.078), (0.006, 0, -0.052)),
            Visual("box", (0.008, 0.032, 0.055), (0.037, 0, -0.050), colour="orange"),
        ],
        "LAnklePitch": [Visual("cylinder", (0.018, 0.050), (0, 0, 0), _ALONG_Y, "grey")],
        "l_ankle": [
            Visual("box", (0.110, 0.066, 0.022), (0.012, 0, -ANKLE_TO_SOLE + sz + 0.011)),
            Visual("box", (0.050, 0.050, 0.020), (0.0, 0, -0.018), colour="white"),
        ],
        "l_sole": [Visual("box", (sx, sy, sz), (SOLE_OFFSET_X, 0, sz / 2), colour="dark")],
        "LShoulder": [Visual("sphere", (0.024,), (0, 0, 0), colour="grey")],
        "LBicep": [
            Visual("box", (0.085, 0.052, 0.052), (0.050, 0.008, 0)),
            Visual("box", (0.040, 0.010, 0.030), (0.050, 0.036, 0), colour="orange"),
        ],
        "LElbow": [Visual("cylinder", (0.020, 0.030), (0, 0, 0), _ALONG_X, "grey")],
        "LForeArm": [Visual("box", (0.050, 0.046, 0.046), (0.028, 0, 0))],
        "l_wrist": [Visual("box", (0.060, 0.040, 0.048), (0.035, 0, -0.004), colour="grey")],
    }
    right = {("R" + k[1:] if k[0] == "L" else "r" + k[1:]): _mirror(v) for k, v in left.items()}
    body: dict[str, list[Visual]] = {
        "torso": [
            Visual("box", (0.090, 0.130, 0.085), (-0.010, 0, 0.068)),          # chest
            Visual("box", (0.072, 0.100, 0.075), (-0.012, 0, -0.010), colour="grey"),  # belly
            Visual("box", (0.060, 0.150, 0.028), (-0.010, 0, -0.060)),         # hip block
            Visual("box", (0.010, 0.080, 0.055), (0.038, 0, 0.068), colour="orange"),  # plate
            Visual("box", (0.022, 0.090, 0.090), (-0.064, 0, 0.040), colour="grey"),   # back
        ],
        "Neck": [Visual("cylinder", (0.018, 0.035), (0, 0, -0.012), colour="grey")],
        "Head": [
            Visual("sphere", (0.058,), (0, 0, 0.055)),
            Visual("box", (0.020, 0.085, 0.030), (0.046, 0, 0.062), colour="dark"),
            Visual("sphere", (0.011,), (0.054, 0.025, 0.064), colour="blue"),
            Visual("sphere", (0.011,), (0.054, -0.025, 0.064), colour="blue"),
            Visual("cylinder", (0.028, 0.012), (-0.004, 0.056, 0.056), _ALONG_Y, "orange"),
            Visual("cylinder", (0.028, 0.012), (-0.004, -0.056, 0.056), _ALONG_Y, "orange"),
        ],
    }
    out = dict(body)
    out.update(left)
    out.update(right)
    return out


def _collision_sole() -> Visual:
    sx, sy, sz = SOLE_SIZE
    return Visual("box", (sx, sy, sz), (SOLE_OFFSET_X, 0, sz / 2))


# ---------------------------------------------------------------------------------------------
# URDF writer
# ---------------------------------------------------------------------------------------------


def _f(x: float) -> str:
    return f"{x:.9g}"


def _v3(v: tuple[float, ...]) -> str:
    return " ".join(_f(float(a)) for a in v)


def _geometry(v: Visual) -> str:
    if v.kind == "box":
        return f'<box size="{_v3(v.dims)}"/>'
    if v.kind == "cylinder":
        return f'<cylinder radius="{_f(v.dims[0])}" length="{_f(v.dims[1])}"/>'
    if v.kind == "sphere":
        return f'<sphere radius="{_f(v.dims[0])}"/>'
    raise ValueError(f"unknown primitive {v.kind!r}")


def _posture_rpy(j: JointFigure, q: float) -> tuple[float, float, float]:
    """rpy of a single-axis rotation by ``q`` about the joint's (unit, coordinate) axis."""
    assert j.axis is not None
    ax = [abs(a) for a in j.axis]
    if sorted(ax) != [0, 0, 1]:
        raise ValueError(f"{j.name}: only coordinate axes can be frozen")
    i = ax.index(1)
    s = q * (1.0 if j.axis[i] > 0 else -1.0)
    rpy = [0.0, 0.0, 0.0]
    rpy[i] = s
    return rpy[0], rpy[1], rpy[2]


@dataclass
class _Writer:
    lines: list[str] = field(default_factory=list)

    def add(self, s: str) -> None:
        self.lines.append(s)


def nao_urdf(name: str = "nao") -> str:
    """Return the URDF text of the primitive-shape NAO H25 V4 model.

    Parameters
    ----------
    name : str
        The robot (skeleton) name.

    Returns
    -------
    str
        A URDF document whose root link is ``torso`` (DART adds a floating root joint).
    """
    w = _Writer()
    w.add('<?xml version="1.0"?>')
    w.add("<!-- Generated by robots/nao/build_urdf.py from ismpc_edu/dart/nao_description.py."
          " Do not edit by hand: see robots/README.md. -->")
    w.add(f'<robot name="{name}">')
    for cname, rgba in COLOURS.items():
        w.add(f'  <material name="{cname}"><color rgba="{_v3(rgba)}"/></material>')
    visuals = _visuals()
    link_names = ["torso"] + [j.child for j in MOVING_JOINTS] + [j.child for j in FRAME_JOINTS]
    for ln in link_names:
        w.add(f'  <link name="{ln}">')
        fig = LINKS.get(ln)
        if fig is None:
            m, c = FRAME_MASS, (0.0, 0.0, 0.0)
            inertia = (_FRAME_INERTIA, _FRAME_INERTIA, _FRAME_INERTIA, 0.0, 0.0, 0.0)
        else:
            m, c, inertia = fig.mass, fig.com, fig.inertia
        ixx, iyy, izz, ixy, ixz, iyz = inertia
        w.add("    <inertial>")
        w.add(f'      <origin xyz="{_v3(c)}" rpy="0 0 0"/>')
        w.add(f'      <mass value="{_f(m)}"/>')
        w.add(f'      <inertia ixx="{_f(ixx)}" ixy="{_f(ixy)}" ixz="{_f(ixz)}" iyy="{_f(iyy)}"'
              f' iyz="{_f(iyz)}" izz="{_f(izz)}"/>')
        w.add("    </inertial>")
        for v in visuals.get(ln, []):
            w.add("    <visual>")
            w.add(f'      <origin xyz="{_v3(v.xyz)}" rpy="{_v3(v.rpy)}"/>')
            w.add(f"      <geometry>{_geometry(v)}</geometry>")
            w.add(f'      <material name="{v.colour}"/>')
            w.add("    </visual>")
        if ln in ("l_sole", "r_sole"):
            v = _collision_sole()
            w.add("    <collision>")
            w.add(f'      <origin xyz="{_v3(v.xyz)}" rpy="0 0 0"/>')
            w.add(f"      <geometry>{_geometry(v)}</geometry>")
            w.add("    </collision>")
        w.add("  </link>")
    for j in MOVING_JOINTS:
        if j.name in FIXED_POSTURE:
            rpy = _posture_rpy(j, FIXED_POSTURE[j.name])
            w.add(f'  <joint name="{j.name}" type="fixed">')
            w.add(f'    <parent link="{j.parent}"/><child link="{j.child}"/>')
            w.add(f'    <origin xyz="{_v3(j.xyz)}" rpy="{_v3(rpy)}"/>')
            w.add("  </joint>")
            continue
        assert j.axis is not None
        w.add(f'  <joint name="{j.name}" type="revolute">')
        w.add(f'    <parent link="{j.parent}"/><child link="{j.child}"/>')
        w.add(f'    <origin xyz="{_v3(j.xyz)}" rpy="0 0 0"/>')
        w.add(f'    <axis xyz="{_v3(j.axis)}"/>')
        w.add(f'    <limit lower="{_f(j.lower)}" upper="{_f(j.upper)}" effort="{_f(j.effort)}"'
              f' velocity="{_f(j.velocity)}"/>')
        w.add("  </joint>")
    for j in FRAME_JOINTS:
        w.add(f'  <joint name="{j.name}" type="fixed">')
        w.add(f'    <parent link="{j.parent}"/><child link="{j.child}"/>')
        w.add(f'    <origin xyz="{_v3(j.xyz)}" rpy="0 0 0"/>')
        w.add("  </joint>")
    w.add("</robot>")
    return "\n".join(w.lines) + "\n"


def total_mass() -> float:
    """Total mass of the model (kg): the figures plus the tiny frame masses."""
    return sum(f.mass for f in LINKS.values()) + FRAME_MASS * len(FRAME_JOINTS)
