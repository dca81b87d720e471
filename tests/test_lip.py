import math

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st

from ismpc_edu.core.lip import (
    DiscreteLIP,
    convergent_component,
    divergent_component,
    divergent_component_rate,
    extended_lip_matrices,
    natural_frequency,
)


@pytest.mark.parametrize("z_c,dt", [(0.33, 0.01), (0.26, 0.05), (0.8, 0.002)])
def test_exact_discretisation_matches_expm(z_c, dt):
    eta = natural_frequency(z_c)
    A, B, E = extended_lip_matrices(eta)
    M = np.zeros((5, 5))
    M[:3, :3] = A
    M[:3, 3] = B
    M[:3, 4] = E
    Phi = sla.expm(M * dt)
    d = DiscreteLIP.build(eta, dt)
    np.testing.assert_allclose(d.Ad, Phi[:3, :3], atol=1e-12)
    np.testing.assert_allclose(d.Bd, Phi[:3, 3], atol=1e-12)
    np.testing.assert_allclose(d.Ed, Phi[:3, 4], atol=1e-12)


def test_eta_paper_value():
    assert natural_frequency(0.33, 9.81) == pytest.approx(math.sqrt(9.81 / 0.33))
    assert natural_frequency(0.33, 9.81) == pytest.approx(5.4523, abs=1e-4)


@settings(max_examples=30, deadline=None)
@given(x=st.floats(-1, 1), v=st.floats(-1, 1), z=st.floats(-1, 1), w=st.floats(-2, 2))
def test_xu_dynamics_eq10_from_eq9(x, v, z, w):
    """Differentiate x_u = x + v/eta along Eq. (9) and compare with Eq. (10)."""
    eta = natural_frequency(0.33)
    xdd = eta**2 * (x - z) + w
    xu_dot = v + xdd / eta
    assert divergent_component_rate(divergent_component(x, v, eta), z, eta, w) == \
        pytest.approx(xu_dot, abs=1e-9)
    # x_s and x_u recombine to x_c
    assert 0.5 * (divergent_component(x, v, eta) + convergent_component(x, v, eta)) == \
        pytest.approx(x)


def test_step_with_constant_inputs_matches_ode_integration():
    from scipy.integrate import solve_ivp

    eta = natural_frequency(0.33)
    A, B, E = extended_lip_matrices(eta)
    x0 = np.array([0.01, -0.05, 0.02])
    u, w = 0.3, 0.71

    sol = solve_ivp(lambda t, s: A @ s + B * u + E * w, (0, 0.05), x0, rtol=1e-11, atol=1e-13)
    d = DiscreteLIP.build(eta, 0.05)
    np.testing.assert_allclose(d.step(x0, u, w), sol.y[:, -1], atol=1e-9)
    # two axes at once
    both = d.step(np.stack([x0, x0], axis=1), np.array([u, 0.0]), np.array([w, 0.0]))
    np.testing.assert_allclose(both[:, 0], sol.y[:, -1], atol=1e-9)
    assert not np.allclose(both[:, 1], both[:, 0])
