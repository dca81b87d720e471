"""From a LIP scenario to the DART scene: the ramps as DART terrain and the footstep plan
as the walker's plan."""

from __future__ import annotations

import numpy as np

from ismpc_edu.core.disturbances import Disturbance
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.dart.nao_description import SOLE_OFFSET_X
from ismpc_edu.dart.plan import Footstep as DartFootstep
from ismpc_edu.dart.plan import WalkPlan
from ismpc_edu.dart.world import RampTerrain as DartRamps
from ismpc_edu.sim.scenario_disturbances import RampTerrain as LipRamps


def terrain_from_disturbance(disturbance: Disturbance) -> DartRamps | None:
    """The DART ramps of a LIP :class:`~ismpc_edu.sim.scenario_disturbances.RampTerrain`
    (else None).

    The LIP's first and last ramps are the flat ground before and after; the ramps in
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
    """The walker's plan for a core :class:`~ismpc_edu.core.footsteps.FootstepPlan`.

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
