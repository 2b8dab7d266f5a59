"""Gains give the designed closed-loop error polynomial s^3 + K2 s^2 + K1 s + K0, eq. (6b)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from hydrotest_controller import DEFAULT_BANDWIDTH, GainError, Gains


def sorted_roots(gains: Gains) -> np.ndarray:
    return np.sort_complex(gains.poles().ravel())


def test_default_is_triple_pole_at_2pi20() -> None:
    gains = Gains.triple_pole()
    w = 2 * math.pi * 20
    assert DEFAULT_BANDWIDTH == pytest.approx(w)
    np.testing.assert_allclose(gains.K2, 3 * w, rtol=1e-15)
    np.testing.assert_allclose(gains.K1, 3 * w**2, rtol=1e-15)
    np.testing.assert_allclose(gains.K0, w**3, rtol=1e-15)


def test_triple_pole_roots_per_dof() -> None:
    w_c = 2 * math.pi * np.array([10.0, 15.0, 20.0, 25.0, 30.0, 35.0])
    gains = Gains.triple_pole(w_c)
    for k in range(6):
        # A triple root is ill-conditioned: np.roots finds it to about eps^(1/3).
        np.testing.assert_allclose(np.polyval([1, gains.K2[k], gains.K1[k], gains.K0[k]],
                                              -w_c[k]), 0.0, atol=1e-9 * gains.K0[k])
        np.testing.assert_allclose(gains.poles()[k], -w_c[k], rtol=1e-4)


def test_arbitrary_poles_roundtrip() -> None:
    poles = np.array([[-50.0, -80.0 + 60.0j, -80.0 - 60.0j]] * 3 + [[-30.0, -40.0, -70.0]] * 3)
    gains = Gains.from_poles(poles)
    for k in range(6):
        np.testing.assert_allclose(np.sort_complex(gains.poles()[k]), np.sort_complex(poles[k]),
                                   rtol=1e-10)
    # s^3 + K2 s^2 + K1 s + K0 of (-30, -40, -70): K2 = 140, K1 = 30*40+30*70+40*70, K0 = 84000
    assert gains.K2[3] == pytest.approx(140.0)
    assert gains.K1[3] == pytest.approx(6100.0)
    assert gains.K0[3] == pytest.approx(84000.0)


def test_one_triple_for_all_dofs() -> None:
    gains = Gains.from_poles(np.array([-10.0, -20.0, -30.0]))
    np.testing.assert_allclose(gains.K0, 6000.0)


@pytest.mark.parametrize(('poles', 'match'), [
    ([-10.0, -20.0, 5.0], 'negative real part'),
    ([-10.0, -20.0 + 3.0j, -20.0 + 3.0j], 'conjugate pairs'),
    ([-10.0, -20.0], r'\(3,\) or \(6, 3\)'),
])
def test_bad_poles_rejected(poles: list, match: str) -> None:
    with pytest.raises(GainError, match=match):
        Gains.from_poles(np.array(poles))


def test_unstable_gains_rejected() -> None:
    with pytest.raises(GainError, match='DOF 2.*not stable'):
        Gains(K0=[1e3] * 6, K1=[2e2] * 6, K2=[10.0, 10.0, 1.0, 10.0, 10.0, 10.0])
    with pytest.raises(GainError, match='K1 must be 6 finite numbers'):
        Gains(K0=[1.0] * 6, K1=[1.0] * 5, K2=[1.0] * 6)
    with pytest.raises(GainError, match='w_c must be > 0'):
        Gains.triple_pole(-1.0)


def test_gains_are_read_only() -> None:
    gains = Gains.triple_pole()
    with pytest.raises(ValueError, match='read-only'):
        gains.K0[0] = 0.0


def test_v_is_eq_6b() -> None:
    gains = Gains.from_poles(np.array([-1.0, -2.0, -3.0]))  # K2 = 6, K1 = 11, K0 = 6
    ref = np.array([[1.0] * 6, [2.0] * 6, [3.0] * 6, [4.0] * 6])
    v = gains.v(np.zeros(6), np.zeros(6), np.zeros(6), ref)
    np.testing.assert_allclose(v, 4.0 + 6 * 3.0 + 11 * 2.0 + 6 * 1.0)
