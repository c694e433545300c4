"""Circuits compared under frequency change, and gaits that change while walking."""
import functools
import json

import numpy as np
import pytest

import hexcpg
from hexcpg.analysis.gait import class_over_time
from hexcpg.sim.presets import quadrature_circuit, reference_circuit
from hexcpg.app.studies.compare_circuits import change_mid_run, phase_error_after
from hexcpg.core.errors import HexcpgError


def test_quadrature_keeps_phases_when_omega_changes_and_chains_do_not():
    errs = {}
    for name, mk in (("quadrature", quadrature_circuit), ("reference", reference_circuit)):
        make = functools.partial(mk, gait="ripple")
        for ratio in (1.2, 1.5):
            t, out, c1 = change_mid_run(make, 1.41, 1.41 * ratio, t_change=10.0, duration=25.0, retune=False)
            errs[name, ratio] = phase_error_after(t, out, c1, 13.0)
    assert errs["quadrature", 1.2] < 1.0 and errs["quadrature", 1.5] < 1.0
    assert 1.0 < errs["reference", 1.2] < errs["reference", 1.5]
    # the re-tuning chain circuit recovers its phases after the change
    t, out, c1 = change_mid_run(functools.partial(reference_circuit, gait="ripple"), 1.41, 1.41 * 1.5,
                                t_change=10.0, duration=25.0, retune=True)
    assert phase_error_after(t, out, c1, 18.0) < 1.0


def test_scheduled_wave_to_tripod_transition(tmp_path):
    sched = [{"time": 0.0, "gait": "wave", "freq": 2.0}, {"time": 10.0, "gait": "tripod", "freq": 2.2, "transition": 3.0}]
    r = hexcpg.walk(tmp_path, duration=22, video=False, schedule=sched)
    tr = r.trajectory
    cot = class_over_time(tr, window=3.0, step=0.5, settle=1.0)
    assert cot[0]["class"] == "wave" and cot[-1]["class"] == "tripod"
    assert not r.summary["fell"]
    dt = tr.t[1] - tr.t[0]
    # the hip target never moves faster than the motor's 5 rad/s; the foot's at most 1 m/s
    assert np.abs(np.diff(tr.hip_target, axis=0)).max() <= 5.0 * dt + 1e-9
    assert np.abs(np.diff(tr.foot_target, axis=0)).max() <= 1.0 * dt
    g = json.loads((tmp_path / "gait.json").read_text())
    assert g["class_over_time"][-1]["class"] == "tripod"
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["parameters"]["schedule"][1]["gait"] == "tripod" and s["parameters"]["schedule"][1]["phase"] == 180.0


def test_schedule_modes_agree():
    kw = dict(duration=8, video=False, schedule="0:gait=ripple;3:gait=tripod", transition=2.0, rtol=1e-9, atol=1e-12)
    a = hexcpg.walk(mode="open", **kw).trajectory
    b = hexcpg.walk(mode="closed", **kw).trajectory
    assert np.max(np.abs(a.hip_target - b.hip_target)) < 1e-6 and np.max(np.abs(a.pos - b.pos)) < 1e-4


@pytest.mark.parametrize("sched,match", [
    ("0:gait=wave;5:gait=ripple;3:gait=tripod", "schedule times must increase"),
    ("2:gait=wave", r"schedule\[0\].time must be 0"),
    ("0:gait=wave;5:phase=400", r"schedule\[1\]: phase must satisfy 0 <= phase < 360 deg"),
    ("0:gait=wave;5:freq=-1", r"schedule\[1\]: freq must satisfy 0.01 <= freq <= 20 Hz"),
    ("0:gait=gallop", r"schedule\[0\].gait must be one of"),
    ("0:gait=wave;5:speed=2", r"schedule\[1\]: unknown key 'speed'"),
    ("0:gait=wave,transition=8;5:gait=tripod", r"schedule\[0\].transition \(8 s\) runs past"),
    ("0:gait=wave;5:turn=3", r"schedule\[1\]: turn must satisfy -1 <= turn <= 1"),
    ("0 gait=wave", "TIME:key=value"),
])
def test_malformed_schedules(sched, match):
    with pytest.raises(HexcpgError, match=match):
        hexcpg.walk(duration=6, video=False, schedule=sched)


def test_schedule_in_a_config_file(hexcpg_run, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('duration = 8.0\ntransition = 2.0\n[video]\nvideo = false\n'
                   '[[schedule]]\ntime = 0.0\ngait = "ripple"\n[[schedule]]\ntime = 4.0\ngait = "tripod"\n')
    rc, so, se = hexcpg_run("walk", "--config", cfg, "--out", tmp_path / "r")
    assert rc == 0, se
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert [f["gait"] for f in s["parameters"]["schedule"]] == ["ripple", "tripod"]
    assert (tmp_path / "r" / "gait.png").exists()


def test_compare_circuits_cli(hexcpg_run, tmp_path):
    rc, so, se = hexcpg_run("compare-circuits", "--gaits", "tripod", "--walk-duration", "6", "--out", tmp_path)
    assert rc == 0, se
    rows = json.loads((tmp_path / "circuits.json").read_text())["rows"]
    ref = next(r for r in rows if r["circuit"] == "reference")
    quad = next(r for r in rows if r["circuit"] == "quadrature")
    assert ref["neurons"] == 23 and quad["neurons"] == 8
    assert quad["error_at_2x_deg"] < 0.5 < ref["error_at_2x_deg"]
    assert quad["lock_time_s"] < ref["lock_time_s"]
    for f in ("lock_in.png", "frequency_mismatch.png", "circuits.csv"):
        assert (tmp_path / f).exists()
