"""Lemma 1: Omega = S D U with S SPD, D = diag(+-1), U unit upper triangular."""

import numpy as np
import pytest

from drake_osprey.lemma1 import sdu_factorize


def assert_lemma1(Omega, S, D, U):
    m = Omega.shape[0]
    # backward-error bound of an LDU without pivoting: c m eps max(|S| |U|)
    atol = 64 * m * np.finfo(float).eps * np.max(np.abs(S) @ np.abs(U))
    np.testing.assert_allclose(S @ D @ U, Omega, rtol=0, atol=atol)
    np.testing.assert_array_equal(S, S.T)
    assert np.all(np.linalg.eigvalsh(S) > 0)
    np.testing.assert_array_equal(D, np.diag(np.diag(D)))
    assert set(np.diag(D)) <= {-1.0, 1.0}
    np.testing.assert_array_equal(np.tril(U, -1), np.zeros((m, m)))
    np.testing.assert_array_equal(np.diag(U), np.ones(m))


def test_osprey_cb(paper):
    CB = paper.model.C_matrix @ paper.model.B_matrix
    # C B written out from eq. (49): rows q, v, p, mu of B.
    expected = np.array(
        [[0.98, 0, 0, 0], [3e-3, 0.06, 0, 0], [0, 0, 1.5, -0.02], [0, 0, -0.09, 0.17]]
    )
    np.testing.assert_allclose(CB, expected, rtol=0, atol=1e-15)
    S, D, U = sdu_factorize(CB)
    assert_lemma1(CB, S, D, U)
    np.testing.assert_array_equal(D, np.eye(4))  # Remark 1: D = I for the Osprey


@pytest.mark.parametrize("seed", range(20))
def test_random_matrices(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 7))
    Omega = rng.normal(size=(m, m))
    S, D, U = sdu_factorize(Omega)
    assert_lemma1(Omega, S, D, U)


def test_negative_pivot_gives_D_not_identity():
    # leading minors: 1, 1*(-1) - 2*2 = -5, ... so the second pivot is negative.
    Omega = np.array([[1.0, 2.0, 0.5], [2.0, -1.0, 1.0], [0.0, 3.0, 2.0]])
    S, D, U = sdu_factorize(Omega)
    assert_lemma1(Omega, S, D, U)
    np.testing.assert_array_equal(np.diag(D), [1.0, -1.0, np.sign(np.linalg.det(Omega) / -5)])


def test_negative_definite_matrix():
    Omega = -np.eye(3) + 0.1 * np.triu(np.ones((3, 3)), 1)
    S, D, U = sdu_factorize(Omega)
    assert_lemma1(Omega, S, D, U)
    np.testing.assert_array_equal(D, -np.eye(3))


@pytest.mark.parametrize(
    "Omega, minor",
    [
        (np.array([[0.0, 1.0], [1.0, 0.0]]), 1),
        (np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 1.0], [0.0, 1.0, 1.0]]), 2),
    ],
)
def test_vanishing_minor_is_named(Omega, minor):
    with pytest.raises(ValueError, match=f"leading principal minor {minor} "):
        sdu_factorize(Omega)


def test_not_square():
    with pytest.raises(ValueError, match="Omega: must be a non-empty square matrix"):
        sdu_factorize(np.ones((2, 3)))
