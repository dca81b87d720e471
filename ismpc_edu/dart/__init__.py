"""Full-body NAO simulation in DART: model, world and terrain, measurements, kinematic
control, walking, and the IS-MPC closed loop.

========================  ==================================================================
module                    what
========================  ==================================================================
``nao_description``       the NAO H25 V4 figures and the URDF writer (primitive shapes)
``model``                 :func:`load_nao`, standing posture (bent knees, soles flat)
``world``                 physics options, flat ground, :class:`RampTerrain`
``measure``               measured ZMP from contact forces, fall detection
``kinematic``             closed-loop IK at 100 Hz driving SERVO joints
``swing``                 swing-foot trajectories
``plan``                  feet and swing timing for the walker
``walker``                :class:`DartWalker` (CoM reference + plan -> measurements)
``frame``                 the support-sole frame of the controller's LIP
``blind_walker``          :class:`BlindWalker`: plans flat, lands by contact, ankle compliance
``sensing``               seeded sensor noise (CoM, CoM velocity, ZMP)
``closed_loop``           :class:`DartClosedLoop`: IS-MPC closed on the robot, one tick a step
``simulate_dart``         :func:`simulate_dart` / :func:`run_dart_scenario` (loops over it)
``compare``               nominal and robust side by side
``maps``                  pass/fail map specs (push, ramps) for :mod:`ismpc_edu.sweep`
``bench``                 closed-loop speed and physics-option benchmarks
========================  ==================================================================
"""

from __future__ import annotations

from ismpc_edu.core.exceptions import require_installed

require_installed(("dartpy",), "dart", "the DART full-body simulation (ismpc_edu.dart)")

from ismpc_edu.dart.model import NAO_URDF, StandingPosture, load_nao, set_standing_posture  # noqa: E402 (after the extra's check)
from ismpc_edu.dart.plan import Footstep, WalkPlan  # noqa: E402 (after the extra's check)
from ismpc_edu.dart.walker import DEFAULT_WALKING_HEIGHT, DartWalker, lip_com_reference  # noqa: E402 (after the extra's check)
from ismpc_edu.dart.world import PhysicsOptions, RampTerrain, make_world  # noqa: E402 (after the extra's check)

__all__ = [
    "NAO_URDF",
    "DEFAULT_WALKING_HEIGHT",
    "DartWalker",
    "Footstep",
    "PhysicsOptions",
    "RampTerrain",
    "StandingPosture",
    "WalkPlan",
    "lip_com_reference",
    "load_nao",
    "make_world",
    "set_standing_posture",
]
