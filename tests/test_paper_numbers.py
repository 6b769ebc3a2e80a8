"""Every number of the paper's section 5 (eq. 48-54), typed here from the paper's text and
compared with what the shipped paper scenario (and the package's equations) use. A changed
entry in ``paper_scenario.yaml`` fails one of these tests: the comparisons are exact
(``atol=0``) because the YAML holds the paper's decimals, except for evaluated functions
(``rtol=1e-15``)."""

import math

import numpy as np
import pytest

from drake_osprey import equations
from drake_osprey.scenario import paper_scenario

# eq. (49), as printed
A_LON = [[-0.15, 11.08, 0.08, 0], [-0.03, -7.17, 0.83, 0], [0, -37.35, -9.96, 0], [0, 0, 1, 0]]
A_LAT = [[-0.69, -0.03, -0.99, 0], [-3.13, -12.92, 1.1, 0], [17.03, -0.10, -0.97, 0],
         [0, 1, -0.03, 0]]  # fmt: skip
B_LON = [[3e-3, 0.06], [1e-5, 1e-4], [0.98, 0], [0, 0]]
B_LAT = [[0, 0], [1.5, -0.02], [-0.09, 0.17], [0, 0]]
C_LON = [[0, 0, 1, 0], [1, 0, 0, 0]]
C_LAT = [[0, 1, 0, 0], [0, 0, 1, 0]]
# eq. (51)
U_DS, H, V0 = 10.12, 15.24, 25.0
GUST_DIRECTION_LON = [-11.1, 7.2, 37.4, 0]
# eq. (52)
A_LONM = [[0.6, -1.1, 0, 0], [2, -2.2, 0, 0], [0, 0, -4, -600], [0, 0, 0.1, -10]]
A_LATM = [[-4, -600, 0, 0], [0.1, -10, 0, 0], [0, 0, 0.6, -1.1], [0, 0, 2, -2.2]]
B_LONM = [[0, 0.5], [0, 0], [10, 0], [0, 0]]
B_LATM = [[0, 0], [10, 0], [0, 0.5], [0, 0]]
# section 5, after eq. (53)
X0 = [1, 0, 0.2, 0, 0, 0.2, 0.2, 0]
# eq. (54), Lambda = 2 I_4, Q = R = I
BETA = [72.4, 81, 79.6, 80.8]
K = [300, 300.03, 300, 300.1]
LAMBDA = 2.0


def blkdiag(a, b):
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    out = np.zeros((a.shape[0] + b.shape[0], a.shape[1] + b.shape[1]))
    out[: a.shape[0], : a.shape[1]] = a
    out[a.shape[0] :, a.shape[1] :] = b
    return out


def u_m_paper(t):
    """Eq. (53) with the unit step u_s(t - a) = 1 for t >= a."""

    def us(s):
        return 1.0 if s >= 0 else 0.0

    return np.array(
        [
            0.2 * (us(t - 2) - us(t - 4)),
            3.0,
            0.2 * (us(t - 4) - us(t - 6)),
            0.2 * math.sin(t) * (us(t - 6) - us(t - 10)),
        ]
    )


@pytest.fixture(scope="module")
def p():
    return paper_scenario()


def exact(actual, expected):
    np.testing.assert_allclose(np.asarray(actual, float), np.asarray(expected, float), rtol=0,
                               atol=0)  # fmt: skip


def test_model_matrices_eq_48_49(p):
    exact(p.model.A_matrix, blkdiag(A_LON, A_LAT))
    exact(p.model.B_matrix, blkdiag(B_LON, B_LAT))
    exact(p.model.C_matrix, blkdiag(C_LON, C_LAT))


def test_state_disturbance_eq_50(p):
    rng = np.random.default_rng(50)
    for _ in range(5):
        x = rng.uniform(-1, 1, 8)
        theta, phi = x[3], x[7]  # x_lon = [v, alpha, q, theta], x_lat = [gamma, p, mu, phi]
        expected = np.array([-9.81 * math.sin(theta), 0, 0, 0, 0.39 * math.sin(phi), 0, 0, 0])
        np.testing.assert_allclose(
            equations.state_disturbance(p.model, x), expected, rtol=1e-15, atol=0
        )


def test_gust_eq_51(p):
    g = p.gust
    exact([g.design_gust_velocity, g.gust_length, g.entry_velocity], [U_DS, H, V0])
    exact(g.direction, GUST_DIRECTION_LON + [0, 0, 0, 0])
    assert g.velocity_index == 0  # d_g integrates v, the first state
    for d_g in (0.0, 3.0, H, 1.5 * H, 2 * H):
        expected = U_DS / (2 * V0) * (1 - math.cos(math.pi * d_g / H))
        expected = expected * np.array(GUST_DIRECTION_LON + [0, 0, 0, 0])
        got = equations.gust_disturbance(g, 1.0, d_g)
        np.testing.assert_allclose(np.asarray(got, float), expected, rtol=1e-15, atol=1e-15)


def test_reference_model_eq_52(p):
    exact(p.reference_model.A_m_matrix, blkdiag(A_LONM, A_LATM))
    exact(p.reference_model.B_m_matrix, blkdiag(B_LONM, B_LATM))
    # y_m = C x_m with the plant's C (eq. 4)
    exact(p.reference_model.initial_state_vector(8), np.zeros(8))


def test_reference_schedule_eq_53(p):
    times = np.concatenate([np.linspace(0, 20, 2001), [2, 4, 6, 10, 3.999999, 9.999999]])
    for t in times:
        np.testing.assert_allclose(
            p.reference_command.evaluate(float(t)), u_m_paper(float(t)), rtol=1e-15, atol=1e-15
        )
    assert p.reference_command.switching_times() == (2.0, 4.0, 6.0, 10.0)


def test_initial_state(p):
    exact(p.initial_state, X0)


def test_gains_eq_54(p):
    exact(p.controller.beta, np.diag(BETA))
    exact(p.controller.K, np.diag(K))
    exact(p.controller.Lambda, LAMBDA * np.eye(4))


def test_weights(p):
    exact(p.weights.Q, np.eye(4))
    exact(p.weights.R, np.eye(4))


def test_lemma1_of_the_paper_CB(p):
    """C B from the typed matrices, and Lemma 1's factors reproduce it (S D U = C B)."""
    CB = blkdiag(C_LON, C_LAT) @ blkdiag(B_LON, B_LAT)
    S, D, U = p.lemma1
    np.testing.assert_allclose(S @ D @ U, CB, rtol=1e-12, atol=1e-15)
