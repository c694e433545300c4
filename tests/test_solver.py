"""The RKF45 / RK4 core against published references, exact solutions and scipy."""
import math
import subprocess

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hexcpg.core.errors import HexcpgError
from hexcpg.solver import rk4, rkf45, tableau

from .conftest import ROOT


def test_watts_shampine_published_logistic_example():
    # Watts & Shampine's RKF45 test problem, relerr = abserr = sqrt(machine eps).
    tol = math.sqrt(np.finfo(float).eps)
    t = np.array([4.0, 8.0, 12.0, 16.0, 20.0])
    sol = rkf45(lambda t, y: 0.25 * y * (1 - y / 20), (0, 20), [1.0], t_eval=t, rtol=tol, atol=tol)
    published = [2.503220, 5.600091, 10.277734, 14.836827, 17.730166]
    exact = 20 / (1 + 19 * np.exp(-t / 4))
    assert sol.success
    np.testing.assert_allclose(sol.y[0], published, atol=1e-6)
    np.testing.assert_allclose(sol.y[0], exact, atol=1e-6)


def test_harmonic_oscillator_matches_cos_and_minus_sin():
    t = np.linspace(0, 2 * np.pi, 97)
    sol = rkf45(lambda t, y: [y[1], -y[0]], (0, 2 * np.pi), [1.0, 0.0], t_eval=t, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sol.y[0], np.cos(t), atol=1e-6)
    np.testing.assert_allclose(sol.y[1], -np.sin(t), atol=1e-6)
    assert sol.y.shape == (2, t.size) and sol.nfev > 0 and sol.n_accepted > 0


@pytest.mark.parametrize("name", ["rkf45", "rk4"])
def test_tableau_identities(name):
    tb = tableau(name)
    a, b, c, e = tb["a"], tb["b"], tb["c"], tb["e"]
    assert np.allclose(np.tril(a, -1), a)  # explicit
    np.testing.assert_allclose(a.sum(axis=1), c, atol=1e-14)
    assert b.sum() == pytest.approx(1.0, abs=1e-14)
    assert e.sum() == pytest.approx(0.0, abs=1e-14)


def _order_conditions(a, b, c):
    """Residuals of the Butcher order conditions up to order 5."""
    A = a
    res = {1: [b.sum() - 1], 2: [b @ c - 1 / 2], 3: [b @ c**2 - 1 / 3, b @ A @ c - 1 / 6],
           4: [b @ c**3 - 1 / 4, b @ (c * (A @ c)) - 1 / 8, b @ A @ c**2 - 1 / 12, b @ A @ A @ c - 1 / 24],
           5: [b @ c**4 - 1 / 5, b @ (c**2 * (A @ c)) - 1 / 10, b @ ((A @ c) ** 2) - 1 / 20,
               b @ (c * (A @ c**2)) - 1 / 15, b @ (c * (A @ A @ c)) - 1 / 30, b @ A @ c**3 - 1 / 20,
               b @ A @ (c * (A @ c)) - 1 / 40, b @ A @ A @ c**2 - 1 / 60, b @ A @ A @ A @ c - 1 / 120]}
    return res


def test_fehlberg_orders_five_and_four():
    tb = tableau("rkf45")
    b5, e = tb["b"], tb["e"]
    b4 = b5 - e
    r5 = _order_conditions(tb["a"], b5, tb["c"])
    r4 = _order_conditions(tb["a"], b4, tb["c"])
    for p in range(1, 6):
        assert np.max(np.abs(r5[p])) < 1e-14, f"propagated solution fails order {p}"
    for p in range(1, 5):
        assert np.max(np.abs(r4[p])) < 1e-14, f"embedded solution fails order {p}"
    assert np.max(np.abs(r4[5])) > 1e-4  # the embedded one really is only 4th order


def test_rk4_measured_convergence_order():
    def f(t, y):
        return [y[1], -y[0]]
    errs = []
    for n in (20, 40, 80, 160):
        s = rk4(f, (0, 2 * np.pi), [1.0, 0.0], n_steps=n, save_every=n)
        errs.append(np.hypot(s.y[0, -1] - 1, s.y[1, -1]))
    slope = -np.polyfit(np.log([20, 40, 80, 160]), np.log(errs), 1)[0]
    assert slope == pytest.approx(4.0, abs=0.15)


def test_rkf45_matches_scipy_on_van_der_pol():
    def vdp(t, y):
        return [y[1], (1 - y[0] ** 2) * y[1] - y[0]]
    t = np.linspace(0, 20, 401)
    ours = rkf45(vdp, (0, 20), [2.0, 0.0], t_eval=t, rtol=1e-9, atol=1e-11)
    ref = solve_ivp(vdp, (0, 20), [2.0, 0.0], method="DOP853", t_eval=t, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(ours.y, ref.y, atol=1e-6)


def test_error_shrinks_with_tolerance():
    t = np.linspace(0, 10, 50)
    errs = []
    for tol in (1e-4, 1e-7, 1e-10):
        s = rkf45(lambda t, y: [y[1], -y[0]], (0, 10), [1.0, 0.0], t_eval=t, rtol=tol, atol=tol * 1e-3)
        errs.append(np.max(np.abs(s.y[0] - np.cos(t))))
    assert errs[0] > errs[1] > errs[2]


def test_exception_in_user_function_propagates():
    def bad(t, y):
        if t > 0.5:
            raise ZeroDivisionError("boom")
        return -y
    with pytest.raises(ZeroDivisionError):
        rkf45(bad, (0, 1), [1.0])


def test_blow_up_is_reported_not_nan():
    s = rkf45(lambda t, y: y**2, (0, 2), [1.0], t_eval=[0.5, 1.5])  # y = 1/(1-t) blows up at t = 1
    assert not s.success and s.status in (-1, -2)
    assert s.t_fail == pytest.approx(1.0, abs=1e-2)
    assert np.all(np.isfinite(s.y))
    assert "step size" in s.message or "non-finite" in s.message


@pytest.mark.parametrize("kwargs,match", [
    ({"rtol": -1}, "rtol must be > 0"),
    ({"atol": 0}, "atol must be > 0"),
    ({"rtol": 2}, r"rtol must be in \(0, 1\)"),
])
def test_bad_tolerances(kwargs, match):
    with pytest.raises(HexcpgError, match=match):
        rkf45(lambda t, y: -y, (0, 1), [1.0], **kwargs)


def test_bad_span():
    with pytest.raises(HexcpgError, match="t1 > t0"):
        rkf45(lambda t, y: -y, (1, 0), [1.0])


def test_c_core_builds_as_plain_library_and_its_tests_pass(tmp_path):
    p = subprocess.run(["make", "-C", str(ROOT / "csrc"), "test", f"BUILD={tmp_path}"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert " 0 failed" in p.stdout
