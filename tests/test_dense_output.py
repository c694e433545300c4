"""RKF45's free dense output, the PI controller and the threaded batch: order
conditions, measured orders, event-located references and bit-identity."""
import math
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hexcpg import reference_circuit
from hexcpg.core.errors import HexcpgError
from hexcpg.solver import rkf45, tableau

from .conftest import ROOT


def _extended(tb):
    """A, c with f(t + h, y_new) appended as a seventh stage (its row is b)."""
    s = tb["stages"]
    a = np.zeros((s + 1, s + 1))
    a[:s, :s] = tb["a"]
    a[s, :s] = tb["b"]
    return a, np.append(tb["c"], 1.0)


def _trees(a, c):
    """(Phi, order, gamma) of the rooted trees of order <= 5."""
    ac = a @ c
    return [(np.ones_like(c), 1, 1), (c, 2, 2), (c**2, 3, 3), (ac, 3, 6), (c**3, 4, 4), (c * ac, 4, 8),
            (a @ c**2, 4, 12), (a @ ac, 4, 24),
            (c**4, 5, 5), (c**2 * ac, 5, 10), (ac**2, 5, 20), (c * (a @ c**2), 5, 15), (c * (a @ ac), 5, 30),
            (a @ c**3, 5, 20), (a @ (c * ac), 5, 40), (a @ a @ c**2, 5, 60), (a @ a @ ac, 5, 120)]


def _weights(d, th):
    return d @ th ** np.arange(1, d.shape[1] + 1)


def _weights_rate(d, th):
    k = np.arange(1, d.shape[1] + 1)
    return d @ (k * th ** (k - 1))


def test_rkf45_dense_output_meets_the_order_conditions_up_to_four():
    tb = tableau("rkf45")
    d = tb["dense"]
    assert d.shape == (7, 4) and tb["dense_order"] == 4
    a, c = _extended(tb)
    trees = _trees(a, c)
    for th in np.linspace(0.0, 1.0, 11):
        w = _weights(d, th)
        for phi, rho, gamma in trees:
            if rho <= 4:
                assert w @ phi == pytest.approx(th**rho / gamma, abs=1e-13), (th, rho, gamma)
    # order exactly 4 inside the step: some fifth-order condition fails there
    w = _weights(d, 0.5)
    assert max(abs(w @ phi - 0.5**rho / gamma) for phi, rho, gamma in trees if rho == 5) > 1e-5


def test_rkf45_dense_output_is_c1_and_ends_on_the_step():
    tb = tableau("rkf45")
    d = tb["dense"]
    np.testing.assert_allclose(_weights(d, 1.0), np.append(tb["b"], 0.0), atol=1e-14)   # y(1) = y_new
    np.testing.assert_allclose(_weights_rate(d, 0.0), np.eye(7)[0], atol=1e-14)        # y'(0) = f(y)
    np.testing.assert_allclose(_weights_rate(d, 1.0), np.eye(7)[6], atol=1e-13)        # y'(1) = f(y_new)
    np.testing.assert_allclose(_weights(d, 0.0), 0.0, atol=0)


def test_rk4_has_no_dense_output_and_is_refused_for_adaptive_use():
    import ctypes as C

    from hexcpg.core import native
    assert tableau("rk4")["dense"].shape == (5, 0)
    y0 = np.zeros(1)
    status = C.c_int(0)
    handle = native.solver_new(native.tableau_rk4(), 1, native.network_rhs_ptr, None, 0, None, 0.0,
                               native.dptr(y0), 1e-6, 1e-9, 0.0, C.byref(status))
    assert not handle and status.value == native.ERR_BAD_ARGUMENT


def test_samples_between_steps_converge_at_fifth_order():
    """Steps of fixed size h (loose tolerance, max_step = first_step = h):
    samples at 0.37 of each step err like the steps themselves, O(h^5)."""
    errs, hs = [], [0.2, 0.1, 0.05, 0.025]
    for h in hs:
        n = round(2 * math.pi / h)
        t = (np.arange(n - 1) + 0.37) * h
        s = rkf45(lambda t, y: [y[1], -y[0]], (0, 2 * math.pi), [1.0, 0.0], t_eval=t, rtol=0.5, atol=10.0,
                  first_step=h, max_step=h)
        assert s.n_rejected == 0
        errs.append(np.max(np.abs(s.y[0] - np.cos(t))))
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert slope == pytest.approx(5.0, abs=0.4)


def test_output_points_cost_no_evaluations_and_do_not_move_the_steps():
    c = reference_circuit(gait="tripod")
    few, many = c.integrate(6.0, sample_rate=10), c.integrate(6.0, sample_rate=1000)
    assert few.stats == many.stats   # the same steps, evaluations and switches
    np.testing.assert_array_equal(few.y, many.y[:, ::100])


@pytest.fixture(scope="module")
def event_reference():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from peers import NetworkArrays, scipy_reference
    c = reference_circuit(gait="tripod")
    t = np.arange(0, 1001) / 100.0
    return c, t, scipy_reference(NetworkArrays(c), c.initial_state(), t)


def test_event_reference_agrees_with_a_tight_plain_solution(event_reference):
    c, t, ref = event_reference
    plain = solve_ivp(c.python_rhs(), (0, 10), c.initial_state(), method="DOP853", t_eval=t,
                      rtol=1e-12, atol=1e-14)
    assert np.max(np.abs(plain.y - ref)) < 1e-7


@pytest.mark.parametrize("rtol", [1e-4, 1e-6, 1e-8])
def test_error_against_the_event_located_reference_follows_the_tolerance(event_reference, rtol):
    c, t, ref = event_reference
    sol = c.integrate(10.0, sample_rate=100, rtol=rtol, atol=rtol * 1e-3)
    m = t >= 2.0
    err = np.max(np.abs(sol.y[:, m] - ref[:, m]))
    assert err < 100 * rtol
    assert sol.stats.n_switches >= 190  # about 20 threshold switches a second, each located
    # the PI controller: a rejected attempt is rare (the elementary controller rejected 10-20 %)
    assert sol.stats.n_rejected <= 0.02 * sol.stats.n_accepted


def test_legs_in_phase_switch_together():
    """In the tripod, LF/LR and LM/RF cross the threshold at one instant; a
    switch missed by rounding would leave a leg neuron stuck (a fault the
    dense output's location once had)."""
    c = reference_circuit(gait="tripod")
    sol = c.integrate(12.0, sample_rate=100)
    legs = sol.legs[:, sol.t >= 6.0]  # the chains into LR have settled by then
    assert np.all(legs.max(axis=1) - legs.min(axis=1) > 2.0)  # every leg neuron swings
    for a, b in (("LF", "LR"), ("LM", "RF")):
        from hexcpg.core.layout import LEGS
        ia, ib = LEGS.index(a), LEGS.index(b)
        assert np.max(np.abs(legs[ia] - legs[ib])) < 1e-5


@pytest.mark.parametrize("threads", [1, 2, 3, np.int64(2)])
def test_batch_is_bit_identical_whatever_the_thread_count(threads):
    base = reference_circuit(gait="tripod")
    variants = [reference_circuit(phase=p) for p in np.linspace(30.0, 330.0, 7)]
    one = base.integrate_batch(variants, 3.0, sample_rate=50, threads=1)
    many = base.integrate_batch(variants, 3.0, sample_rate=50, threads=threads)
    for a, b, v in zip(one, many, variants):
        np.testing.assert_array_equal(a.y, b.y)
        assert a.stats == b.stats
        np.testing.assert_array_equal(v.integrate(3.0, sample_rate=50).y, b.y)


@pytest.mark.parametrize("threads", [0, -1, 1.5, True, "2"])
def test_bad_thread_counts_are_refused(threads):
    c = reference_circuit(gait="tripod")
    with pytest.raises(HexcpgError, match="threads must be a whole number >= 1"):
        c.integrate_batch([c], 1.0, threads=threads)


def _self_loop(weight: float):
    """The tripod circuit with one chain neuron feeding itself (loop gain 2 x weight)."""
    import dataclasses

    from hexcpg.circuit.network import Circuit
    spec = reference_circuit(gait="tripod").spec
    neurons = tuple(dataclasses.replace(n, inputs=n.inputs + (("y3", weight),)) if n.name == "y3" else n
                    for n in spec.neurons)
    return Circuit(dataclasses.replace(spec, neurons=neurons))


def test_a_runaway_state_is_reported_from_the_solvers_sample_maximum():
    from hexcpg.core.errors import DivergenceError
    runaway, stable = _self_loop(3.0), _self_loop(0.1)
    with pytest.raises(DivergenceError, match=r"state 'y3' reached .* by t = 0\.\d+ s"):
        runaway.integrate(2.0)
    with pytest.raises(DivergenceError, match=r"state 'y3' reached"):
        stable.integrate_batch([stable, runaway], 2.0)
    ok = stable.integrate_batch([stable], 2.0)[0]
    assert ok.stats.n_switches > 0 and np.max(np.abs(ok.y)) < 1e3  # amplified, bounded


def test_an_integrated_circuit_still_pickles_and_its_copy_integrates_alike():
    import pickle
    c = reference_circuit(gait="tripod")
    a = c.integrate(2.0)
    copy = pickle.loads(pickle.dumps(c))
    np.testing.assert_array_equal(copy.integrate(2.0).y, a.y)
