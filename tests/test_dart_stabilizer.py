"""Issue 18: the stabilizer between IS-MPC and the kinematic layer, IS-MPC fed the
estimated robot, the loop gains as --set names, and the undisturbed walks (contact ZMP
inside the support polygon at every tick)."""

import dataclasses
import json
import math

import numpy as np
import pytest

from ismpc_edu.cli.main import _dart_scenario_options, main
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.lip import DiscreteLIP
from ismpc_edu.core.params import preset
from ismpc_edu.dart.closed_loop import DartClosedLoop
from ismpc_edu.dart.loop_sets import apply_loop_sets, split_loop_sets
from ismpc_edu.dart.simulate_dart import DartOptions, run_dart_scenario
from ismpc_edu.dart.stabilizer import Stabilizer, StabilizerGains, polygon_distance
from ismpc_edu.sim.scenarios import DART_DEFAULTS, ScenarioOptions

pytestmark = pytest.mark.dart

ETA, DT = math.sqrt(9.81 / 0.26), 0.01


def _dcm_error_after(k: float, seconds: float) -> float:
    """A robot whose ZMP is the stabilizer's z_d (ideal ZMP tracking), starting 1 cm
    off the pattern's DCM: the DCM error after ``seconds``."""
    lip = DiscreteLIP.build(ETA, DT)
    st = Stabilizer(StabilizerGains(dcm_gain=k, max_zmp_offset=0.1), lip, ETA, DT)
    st.reset((0.0, 0.0), (0.0, 0.0))
    robot = np.array([[0.01, 0.0], [0.0, 0.0], [0.0, 0.0]])
    for _ in range(int(round(seconds / DT))):
        st.reference(robot[0], robot[1], (0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
        robot = lip.step(np.array([robot[0], robot[1], st.zmp_desired]), (0.0, 0.0),
                         (0.0, 0.0))
    xi = robot[0] + robot[1] / ETA
    return float(xi[0] - (st.pattern_com[0] + st.pattern_velocity[0] / ETA))


@pytest.mark.parametrize("k", [2.0, 3.0, 0.5])
def test_dcm_error_obeys_eta_one_minus_k(k):
    """xi_e_dot = eta (1 - k) xi_e: decays for k > 1, grows for k < 1 (docstring); with
    z_d held over each tick, exactly xi_e <- (e^{eta dt} + k (1 - e^{eta dt})) xi_e."""
    got = _dcm_error_after(k, 0.3)
    e = math.exp(ETA * DT)
    assert got == pytest.approx(0.01 * (e + k * (1.0 - e)) ** 30, rel=1e-9)
    assert (got < 0.01) == (k > 1.0)


def test_zmp_distribution_and_polygon_distance():
    lip = DiscreteLIP.build(ETA, DT)
    st = Stabilizer(StabilizerGains(), lip, ETA, DT)
    left = np.array([[0.0, 0.05], [0.1, 0.05], [0.1, 0.1], [0.0, 0.1]])
    right = left - np.array([0.0, 0.15])
    both = {"L": True, "R": True}
    alpha, cops = st.distribution((0.05, 0.0), {"L": left, "R": right}, both)
    assert alpha == pytest.approx(0.5 + 0.0 / 0.15, abs=1e-12)
    np.testing.assert_allclose(cops["L"], (0.05, 0.05))
    np.testing.assert_allclose(cops["R"], (0.05, -0.05))
    alpha, _ = st.distribution((0.05, 0.075), {"L": left, "R": right}, both)
    assert alpha == pytest.approx(1.0)
    alpha, cops = st.distribution((0.05, 0.0), {"L": left, "R": right},
                                  {"L": False, "R": True})
    assert alpha == 0.0 and set(cops) == {"R"}
    poly = np.vstack([left, right])
    assert polygon_distance((0.05, 0.0), poly) == pytest.approx(0.05)
    assert polygon_distance((0.12, 0.0), poly) == pytest.approx(-0.02)
    for point in ((0.05, 0.07), (0.2, 0.3), (-0.01, 0.06)):  # one sole, corners in order
        assert polygon_distance(point, left, hull=False) == pytest.approx(
            polygon_distance(point, left), abs=1e-15)


def test_gains_and_loop_sets_name_parameter_range_and_value():
    with pytest.raises(ParameterError, match=r"dcm_gain.*10.*20"):
        StabilizerGains(dcm_gain=20.0)
    rest, loop = split_loop_sets(["T_c=1", "dcm_gain=1.5", "observer_rate=2",
                                  "blend_gain=0.05", "feedback=blend"])
    assert rest == ["T_c=1"] and set(loop) == {"dcm_gain", "observer_rate", "blend_gain",
                                               "feedback"}
    opt = apply_loop_sets(DartOptions(), loop)
    assert opt.stabilizer.dcm_gain == 1.5 and opt.observer.disturbance_rate == 2.0
    assert opt.blend_gains == (0.05, 0.05, 0.05) and opt.feedback == "blend"
    for bad, words in (({"blend_gain": "1.5"}, ("blend_gain", "[0, 1]", "1.5")),
                       ({"observer_rate": "x"}, ("observer_rate", "number", "'x'")),
                       ({"feedback": "oracle"}, ("feedback", "estimate", "oracle")),
                       ({"cop_admittance": "-1"}, ("cop_admittance", "[0, 50]", "-1"))):
        with pytest.raises(ParameterError) as err:
            apply_loop_sets(DartOptions(), bad)
        assert all(w in str(err.value) for w in words)


def test_cli_loop_sets_help_errors_and_the_default_feedback(capsys):
    assert main(["simulate", "--plant", "dart", "--scenario", "none", "--duration", "0.2",
                 "--set", "dcm_gain=20", "--json"]) == 2
    err = capsys.readouterr().err
    assert "dcm_gain" in err and "[0, 10]" in err and "'20'" in err
    runs = []
    for extra in ([], ["--set", "feedback=estimate"]):
        assert main(["simulate", "--plant", "dart", "--scenario", "none", "--duration", "1",
                     "--json", *extra]) == 0
        data = json.loads(capsys.readouterr().out)
        data.pop("wall_s")
        runs.append(data)
    assert runs[0] == runs[1] and runs[0]["feedback"] == "estimate"
    assert main(["simulate", "--plant", "dart", "--scenario", "none", "--duration", "1",
                 "--json", "--set", "feedback=blend"]) == 0
    blend = json.loads(capsys.readouterr().out)
    assert blend["feedback"] == "blend" and blend["distance_m"] != runs[0]["distance_m"]
    try:
        main(["simulate", "--help"])
    except SystemExit:
        pass
    out = capsys.readouterr().out
    for name in ("dcm_gain", "cop_admittance", "force_admittance", "observer_rate",
                 "blend_gain", "feedback"):
        assert f"  {name} = " in out


def test_min_slope_deg_zero_reaches_the_dart_scenario(capsys):
    """--set min_slope_deg=0 equals the LIP default but differs from DART's 1.5 deg: it
    must not be dropped."""
    opts = _dart_scenario_options(ScenarioOptions(min_slope_deg=0.0), {"min_slope_deg"})
    assert opts.min_slope_deg == 0.0 != DART_DEFAULTS.min_slope_deg
    assert _dart_scenario_options(ScenarioOptions(), set()) == DART_DEFAULTS
    assert main(["simulate", "--plant", "dart", "--scenario", "ramps", "--duration", "0.3",
                 "--set", "min_slope_deg=0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["sim_time_s"] == pytest.approx(0.3)


def test_foot_damping_moves_the_stance_feet():
    """With the CoP admittance on, the stance soles get tilt offsets from their measured
    wrenches, and the run differs from the one without (the check can fail)."""
    def run(gains):
        loop = DartClosedLoop("none", "nominal", duration=1.5,
                              options=DartOptions(stabilizer=gains))
        tilts = []
        while not loop.done:
            loop.step()
            fo = loop.walker.foot_offsets  # None: the feet are not moved (both gains 0)
            tilts.append(0.0 if fo is None else max(abs(fo[s].tilt).max() for s in "LR"))
        return loop.result(), max(tilts)

    on, tilt_on = run(StabilizerGains(cop_admittance=2.0))
    off, tilt_off = run(StabilizerGains())
    assert tilt_off == 0.0 and tilt_on > 1e-4
    assert np.max(np.abs(on.com - off.com)) > 1e-5


@pytest.fixture(scope="module")
def flat_walks():
    """--preset paper (nao_dart), --scenario none, 10 s, noise seeds 0-4, both
    controllers, the default loop (feedback="estimate" with the stabilizer)."""
    return {(c, s): run_dart_scenario("none", c, gait=preset("nao_dart"), duration=10.0,
                                      seed=s)
            for c in ("nominal", "robust") for s in range(5)}


def test_both_controllers_walk_flat_ground_with_the_zmp_in_the_polygon(flat_walks):
    for (ctrl, seed), res in flat_walks.items():
        e = res.extra
        assert e["feedback"] == "estimate", (ctrl, seed)
        assert not e["fell"] and res.sim_time_s == pytest.approx(10.0), (ctrl, seed)
        assert e["steps_completed"] >= 16, (ctrl, seed)
        margin = e["zmp_margin"]
        assert np.isfinite(margin).mean() > 0.99
        assert e["zmp_outside_polygon_ticks"] == 0, (ctrl, seed)
        assert np.nanmin(margin) > -1e-5 and e["zmp_polygon_margin_min_m"] == np.nanmin(margin)
        # the fed ZMP state is IS-MPC's own: it equals the model successor of the last tick
        st = e["mpc_state"]
        np.testing.assert_allclose(st[1:, 2], e["next_state"][:-1, 2], atol=1e-12)


def test_outcome_rows_and_their_summary():
    """python -m ismpc_edu.dart.outcomes: a row is what the run gave; the summary counts
    the rows (here two 1 s runs, one pushed hard enough to fall)."""
    from ismpc_edu.dart.outcomes import Outcome, run_outcome, summarise

    o = run_outcome("paper", "none", "nominal", noise_seed=1, duration=1.0)
    assert isinstance(o, Outcome) and not o.fell and o.noise_seed == 1
    assert o.outside_ticks == 0 and o.band_max is None
    fell = dataclasses.replace(o, fell=True, fall_time=0.7, infeasible=3, noise_seed=2)
    s = summarise([o, fell])[0]
    assert (s["walked"], s["runs"], s["fall_times"], s["infeasible_total"],
            s["runs_with_infeasible"]) == (1, 2, [0.7], o.infeasible + 3,
                                           1 + (o.infeasible > 0))
    with pytest.raises(ParameterError, match="config must be one of"):
        run_outcome("nope", "none", "nominal")


def test_sensitivity_settings_move_each_gain_or_turn_a_part_on():
    from ismpc_edu.dart.sensitivity import ON_VALUES, settings

    got = dict.fromkeys(["observer_rate", "blend_gain", "dcm_gain"])
    pairs = settings("paper")
    assert ("observer_rate", 0.25) in pairs and ("observer_rate", 0.75) in pairs
    assert not any(g == "blend_gain" for g, _ in pairs)  # paper feeds the estimate
    assert ("dcm_gain", ON_VALUES["dcm_gain"]) in pairs
    blend = dict(settings("certified"))
    assert "blend_gain" in blend and set(got) <= set(blend)
    assert [v for g, v in settings("certified") if g == "blend_gain"] == [0.01, 0.03]


def test_one_gait_is_the_shortest_horizon_nominal_can_walk_and_r_satisfies_20_22_23():
    """outcomes.one_gait: T_c 0.45 s is the shortest control horizon on the 0.05 s grid
    with every nominal QP feasible undisturbed on the exact LIP (0.4 s is not), and its r
    lies within Eq. (20) and above the exact (22)/(23) for the paper's Delta^max."""
    from ismpc_edu.core.feasibility import restriction_slope_bounds
    from ismpc_edu.dart.certification import r_min_split
    from ismpc_edu.dart.outcomes import CONFIGS, one_gait
    from ismpc_edu.sim.simulate import run_scenario

    g = one_gait()
    assert (g.control_horizon, g.delta, g.control_dt) == (0.45, 0.01, 0.01)
    shorter = g.replace(control_horizon=0.4, preview_horizon=1.4)
    assert run_scenario("none", "nominal", gait=g).summary()["infeasible_steps"] == 0
    assert run_scenario("none", "nominal", gait=shorter).summary()["infeasible_steps"] > 500
    for scenario in ("push", "ramps"):
        rp = CONFIGS["one_gait"].robust(scenario, g)
        r_max = g.zmp_box / (2 * g.control_horizon)
        assert rp.r <= r_max
        if scenario == "ramps":
            assert restriction_slope_bounds(g, 0.28, 2, form="exact").r_min <= rp.r
        else:  # the rate-limited w_m: jump 1 m/s^3 x 0.01 s
            assert r_min_split(g, 0.08, 0.01) <= rp.r
