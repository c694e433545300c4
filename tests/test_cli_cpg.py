"""`hexcpg cpg` end to end: files, columns, summary, figures, errors."""
import json

import numpy as np
import pytest

from hexcpg.core.files import read_csv


def test_cpg_writes_neurons_summary_and_figures(hexcpg_run, tmp_path):
    out = tmp_path / "cpg"
    rc, so, se = hexcpg_run("cpg", "--gait", "tripod", "--duration", "12", "--out", out)
    assert rc == 0, se
    header, data = read_csv(out / "neurons.csv")
    assert header == ["t"] + [f"y{i}" for i in range(23)] + [f"out_{l}" for l in ("LF", "LM", "LR", "RF", "RM", "RR")] \
        + [f"leg_{l}" for l in ("LF", "LM", "LR", "RF", "RM", "RR")]
    assert data.shape[0] == 12 * 200 + 1
    np.testing.assert_allclose(np.diff(data[:, 0]), 1 / 200, atol=1e-9)
    np.testing.assert_array_equal(data[:, header.index("out_LM")], data[:, header.index("y4")])
    s = json.loads((out / "summary.json").read_text())
    assert s["parameters"]["gait"] == "tripod" and s["parameters"]["phase"] == 180
    for leg, tgt in {"LF": 0, "LM": 180, "LR": 0, "RF": 180, "RM": 0, "RR": 180}.items():
        assert s["legs"][leg]["target_deg"] == tgt
        assert abs(s["legs"][leg]["error_deg"]) < 0.5
        assert s["legs"][leg]["amplitude"] == pytest.approx(1.5, rel=1e-3)
    assert s["solver"]["steps_accepted"] > 0 and s["solver"]["rhs_evaluations"] > 0
    assert "steps_rejected" in s["solver"]
    for fig in ("oscillator.png", "phase_shift_neuron.png", "chain.png", "leg_outputs.png"):
        assert (out / fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "LM" in so and "measured" in so


def test_cpg_quadrature_and_phase(hexcpg_run, tmp_path):
    rc, so, se = hexcpg_run("cpg", "--circuit", "quadrature", "--phase", "45", "--freq", "2",
                            "--duration", "8", "--no-figures", "--out", tmp_path)
    assert rc == 0, se
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["n_states"] == 8 and s["legs"]["LR"]["target_deg"] == 90


@pytest.mark.parametrize("args,match", [
    (["--omega", "-1"], "omega must satisfy 0.0628319 <= omega <= 125.664 rad/s, got -1"),
    (["--phase", "400"], "phase must satisfy 0 <= phase < 360 deg, got 400"),
    (["--circuit", "nope.toml"], "circuit file 'nope.toml' does not exist"),
    (["--duration", "0"], "--duration must satisfy 0 < duration <= 100000 s, got 0"),
])
def test_cpg_bad_input_is_one_line(hexcpg_run, tmp_path, args, match):
    rc, so, se = hexcpg_run("cpg", *args, "--no-figures", "--out", tmp_path)
    assert rc == 2
    assert se.strip().count("\n") == 0 and match in se and "Traceback" not in se


def test_unknown_gait_is_refused_by_the_parser(hexcpg_run, tmp_path):
    rc, so, se = hexcpg_run("cpg", "--gait", "gallop", "--out", tmp_path)
    assert rc == 2 and "invalid choice: 'gallop'" in se and "Traceback" not in se


def test_help_explains_units(hexcpg_run):
    rc, so, _ = hexcpg_run("cpg", "--help")
    assert rc == 0 and "[Hz]" in so and "[deg]" in so and "[s]" in so
    rc, so, _ = hexcpg_run("--help")
    assert rc == 0 and "cpg" in so


def test_cpg_and_walk_with_a_circuit_file(hexcpg_run, tmp_path):
    import hexcpg
    from hexcpg.circuit import spec_to_toml
    f = tmp_path / "mine.toml"
    f.write_text(spec_to_toml(hexcpg.reference_circuit(gait="ripple", thresh=1.22, freq=1.25).spec))
    rc, so, se = hexcpg_run("cpg", "--circuit", f, "--duration", "10", "--out", tmp_path / "c")
    assert rc == 0, se
    s = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert abs(s["legs"]["LR"]["error_deg"]) < 0.5 and s["legs"]["LR"]["target_deg"] == 180
    rc, so, se = hexcpg_run("walk", "--circuit", f, "--duration", "6", "--no-video", "--out", tmp_path / "w")
    assert rc == 0, se
    assert json.loads((tmp_path / "w" / "summary.json").read_text())["mean_forward_speed_m_s"] > 0.05
    rc, so, se = hexcpg_run("walk", "--circuit", f, "--gait", "wave", "--duration", "2", "--out", tmp_path / "x")
    assert rc == 2 and "gait applies to the built-in circuits" in se
