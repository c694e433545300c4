"""The seed's circuit: Hopf oscillator, phase-shift neurons, chains, gaits."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import hexcpg
from hexcpg.circuit.phases import fundamental, wrap180
from hexcpg.circuit import phase_shift_constants, spec_to_toml, target_phases
from hexcpg.sim.presets import quadrature_circuit, reference_circuit
from hexcpg.core.errors import HexcpgError
from hexcpg.solver import rkf45


def _hopf(alpha, mu, omega):
    def f(t, y):
        rad = alpha * (mu - y[0] ** 2 - y[1] ** 2)
        return [rad * y[0] - omega * y[1], omega * y[0] + rad * y[1]]
    return f


def test_hopf_radius_approaches_sqrt_mu_and_larger_alpha_is_faster():
    mu, omega = 2.25, 2 * np.pi * 1.25
    t = np.linspace(0, 10, 2001)
    times = {}
    for alpha in (1.0, 5.0):
        s = rkf45(_hopf(alpha, mu, omega), (0, 10), [0.15, 0.0], t_eval=t, rtol=1e-10, atol=1e-12)
        r = np.hypot(s.y[0], s.y[1])
        assert abs(r[-1] - math.sqrt(mu)) < 1e-4
        times[alpha] = t[np.argmax(np.abs(r - math.sqrt(mu)) < 0.01 * math.sqrt(mu))]
    assert times[5.0] < times[1.0]


@pytest.mark.parametrize("phase", [5, 15, 30, 45, 60, 75, 85])
def test_single_phase_shift_neuron_lag_and_gain(phase):
    omega, mu = 2 * np.pi * 1.25, 2.25
    tau, k = phase_shift_constants(phase, omega)
    base = _hopf(5.0, mu, omega)

    def f(t, y):
        return [*base(t, y[:2]), (-y[2] + k * y[0]) / tau]

    t_end = 30 * tau + 8.0
    t = np.linspace(t_end - 4 * 2 * np.pi / omega, t_end, 1601)
    s = rkf45(f, (0, t_end), [math.sqrt(mu), 0, 0], t_eval=t, rtol=1e-10, atol=1e-12)
    a_in, lag_in = fundamental(s.t, s.y[0], omega)
    a_out, lag_out = fundamental(s.t, s.y[2], omega)
    assert abs(wrap180(lag_out - lag_in - phase)) < 0.1
    assert abs(a_out / a_in - 1) < 1e-3


@pytest.mark.parametrize("phase", [0.0, 90.0, 120.0, -5.0])
def test_single_neuron_outside_0_90_is_refused(phase):
    with pytest.raises(HexcpgError, match=r"phase shift of one neuron must be in \(0, 90\) degrees"):
        phase_shift_constants(phase, 7.0)


PHASES = [60.0, 90.0, 180.0, 0.0, 30.0, 45.0, 137.5, 250.0, 300.0]


@pytest.mark.parametrize("builder", [reference_circuit, quadrature_circuit])
@pytest.mark.parametrize("freq", [0.6, 1.25, 2.5])
def test_circuits_reach_target_phases(builder, freq):
    for phase in PHASES:
        sol = builder(phase=phase, freq=freq).integrate(25.0, sample_rate=100)
        for row in sol.phase_table:
            assert abs(row["error_deg"]) < 0.5, (phase, freq, row)
            assert row["amplitude"] == pytest.approx(1.5, rel=2e-3)


def test_reference_indices_follow_the_seed():
    c = reference_circuit(gait="tripod")
    assert c.n_states == 23
    names = c.state_names
    out = {leg: names[int(np.argmax(row))] for leg, row in zip(hexcpg.LEGS, c.output_matrix)}
    assert out == {"LF": "y0", "LM": "y4", "LR": "y7", "RF": "y10", "RM": "y13", "RR": "y16"}
    assert [names[i] for i in c.leg_index] == [f"y{i}" for i in range(17, 23)]
    # the leg neuron of LF is driven by y0, as in the seed's code
    assert c.spec.neurons[15].inputs == (("y0", 1.0),)


def test_gait_target_tables():
    assert target_phases(180) == {"LF": 0, "LM": 180, "LR": 0, "RF": 180, "RM": 0, "RR": 180}
    assert target_phases(60) == {"LF": 0, "LM": 60, "LR": 120, "RF": 180, "RM": 240, "RR": 300}
    assert target_phases(90) == {"LF": 0, "LM": 90, "LR": 180, "RF": 180, "RM": 270, "RR": 0}
    for gait, phase in (("wave", 60), ("ripple", 90), ("tripod", 180)):
        assert reference_circuit(gait=gait).targets == target_phases(phase)


def test_reference_circuit_agrees_with_scipy_at_tight_tolerance():
    c = reference_circuit(gait="ripple")
    t = np.arange(0, 10.0 + 1e-9, 0.01)
    ref = solve_ivp(c.python_rhs(), (0, 10), c.initial_state(), method="DOP853", t_eval=t,
                    rtol=1e-10, atol=1e-12)
    ours = c.integrate(10.0, sample_rate=100, rtol=1e-8, atol=1e-10)
    m = t >= 2.0
    assert np.max(np.abs(ours.y[:, m] - ref.y[:, m])) < 1e-4
    assert ours.stats.n_switches > 50  # the threshold drive really switched


def test_batch_equals_one_by_one():
    base = reference_circuit(gait="tripod")
    variants = [reference_circuit(phase=p) for p in (40.0, 100.0, 200.0)]
    batch = base.integrate_batch(variants, 6.0, sample_rate=50)
    for v, b in zip(variants, batch):
        np.testing.assert_array_equal(v.integrate(6.0, sample_rate=50).y, b.y)


def test_toml_round_trip_gives_the_same_circuit(tmp_path):
    for c in (reference_circuit(gait="wave"), quadrature_circuit(gait="ripple")):
        p = tmp_path / f"{c.name}.toml"
        p.write_text(spec_to_toml(c.spec))
        loaded = hexcpg.load_circuit(p)
        a, b = c.integrate(4.0), loaded.integrate(4.0)
        np.testing.assert_allclose(a.y, b.y, rtol=0, atol=1e-12)
        assert loaded.targets == c.targets


def test_file_circuit_overrides_retune_phase_neurons(tmp_path):
    p = tmp_path / "ref.toml"
    p.write_text(spec_to_toml(reference_circuit(gait="wave").spec))
    c = hexcpg.load_circuit(p, freq=2.0)
    assert c.omega == pytest.approx(4 * np.pi)
    for row in c.integrate(15.0).phase_table:
        assert abs(row["error_deg"]) < 0.5


USER_CIRCUIT = """
name = "two-neuron"
[oscillator]
states = ["x", "v"]
freq = 1.0
[[neuron]]
name = "lag"
kind = "phase_shift"
phase = 45.0
inputs = { x = 1.0 }
{legs_neurons}
[outputs]
LF = "x"
LM = "lag"
LR = "x"
RF = {{ x = -1.0 }}
RM = {{ lag = -1.0 }}
RR = {{ x = -1.0 }}
[legs]
LF = "l0"
LM = "l1"
LR = "l2"
RF = "l3"
RM = "l4"
RR = "l5"
"""


def _user_circuit(extra=""):
    legs = "\n".join(f'[[neuron]]\nname = "l{i}"\nkind = "threshold"\ntau = 0.2\nthresh = 1.0\ninputs = {{ x = 1.0 }}'
                     for i in range(6))
    return USER_CIRCUIT.replace("{legs_neurons}", legs + extra).replace("{{", "{").replace("}}", "}")


def test_user_circuit_file_runs(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text(_user_circuit())
    sol = hexcpg.load_circuit(p).integrate(12.0)
    lm = next(r for r in sol.phase_table if r["leg"] == "LM")
    rf = next(r for r in sol.phase_table if r["leg"] == "RF")
    assert lm["measured_deg"] == pytest.approx(45.0, abs=0.5)
    assert rf["measured_deg"] == pytest.approx(180.0, abs=0.5)


@pytest.mark.parametrize("mutate,match", [
    (lambda s: s.replace("phase = 45.0", "phase = 95.0"), r"neuron 'lag': phase shift of one neuron must be in \(0, 90\)"),
    (lambda s: s.replace('inputs = { x = 1.0 }\n', 'inputs = { nope = 1.0 }\n', 1), r"neuron 'lag': input 'nope' is not a state"),
    (lambda s: s.replace('kind = "phase_shift"', 'kind = "sigmoid"'), "kind must be one of phase_shift, threshold"),
    (lambda s: s.replace("freq = 1.0", "freq = -1.0"), r"oscillator.freq must satisfy 0.01 <= freq <= 20 Hz, got -1"),
    (lambda s: s.replace('LM = "l1"', 'LM = "lag"'), "legs.LM: 'lag' is not a threshold neuron"),
    (lambda s: s.replace("[outputs]", "[outputs]\nXX = \"x\""), "unknown leg 'XX'"),
    (lambda s: s + "\n[[[broken", "is not valid TOML"),
    (lambda s: s.replace("phase = 45.0", "phase = 45.0\nspeed = 3"), "unknown field 'speed'"),
])
def test_malformed_circuit_files_name_the_field(tmp_path, mutate, match):
    p = tmp_path / "bad.toml"
    p.write_text(mutate(_user_circuit()))
    with pytest.raises(HexcpgError, match=match):
        hexcpg.load_circuit(p)


@pytest.mark.parametrize("kwargs,match", [
    ({"omega": -1.0}, r"omega must satisfy 0.0628319 <= omega <= 125.664 rad/s, got -1"),
    ({"freq": 0.0}, r"freq must satisfy 0.01 <= freq <= 20 Hz, got 0"),
    ({"gait": "gallop"}, "gait must be one of wave, ripple, tripod"),
    ({"phase": 360.0}, r"phase must satisfy 0 <= phase < 360 deg, got 360"),
    ({"alpha": -2.0}, r"alpha must satisfy 0 < alpha <= 1000 1/s, got -2"),
    ({"mu": float("nan")}, "mu must be finite"),
    ({"tau1": 0.0}, r"tau1 must satisfy 0 < tau1 <= 100 s, got 0"),
    ({"speed": 1.0}, "unknown circuit option 'speed'"),
])
def test_bad_circuit_options(kwargs, match):
    with pytest.raises(HexcpgError, match=match):
        reference_circuit(**kwargs)


def test_bad_integration_options():
    c = reference_circuit()
    with pytest.raises(HexcpgError, match="duration must be > 0 s"):
        c.integrate(-1)
    with pytest.raises(HexcpgError, match="sample_rate must be > 0 Hz"):
        c.integrate(1, sample_rate=0)


def test_lock_by_zero_crossings_separates_phase_from_amplitude():
    """Signals at their exact target lags whose amplitude grows from zero:
    the zero-crossing error is nil at every crossing (a one-period fit would
    see the growth as a phase error), so they lock at their first crossings;
    the quadrature circuit does exactly that, the reference chains later."""
    from types import SimpleNamespace

    import hexcpg
    from hexcpg.app.studies.compare_circuits import crossing_errors, lock_time
    from hexcpg.circuit.builders import target_phases
    w = 2 * np.pi * 1.5
    t = np.linspace(0, 6, 6001)
    targets = target_phases(90.0)
    lags = np.radians([targets[leg] for leg in ("LF", "LM", "LR", "RF", "RM", "RR")])
    out = (1 - np.exp(-t / 1.5)) * np.cos(w * t[None, :] - lags[:, None])
    sol = SimpleNamespace(t=t, outputs=out, circuit=SimpleNamespace(omega=w))
    times, errs, legs = crossing_errors(sol, targets)
    assert errs.max() < 0.05
    first = max(times[legs == i][0] for i in range(6))
    assert lock_time(times, errs, legs) == pytest.approx(first)
    for gait in ("ripple", "tripod"):
        q, r = hexcpg.quadrature_circuit(gait=gait), hexcpg.reference_circuit(gait=gait)
        qs, rs = q.integrate(12.0, sample_rate=1000), r.integrate(12.0, sample_rate=1000)
        qt, qe, ql = crossing_errors(qs, q.targets)
        assert qe.max() < 0.05
        assert lock_time(qt, qe, ql) == pytest.approx(max(qt[ql == i][0] for i in range(6)))
        assert lock_time(*crossing_errors(rs, r.targets)) > lock_time(qt, qe, ql) + 0.5
