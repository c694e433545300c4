"""The three controllers: cpg unchanged, the hybrid's reflexes in
constructed situations, its circuit feedback against theory, and the
rule-based legs walking a regular emergent gait.

With load_feedback = 0 the hybrid's circuit reads no sensor, so its state
is exactly the open-loop circuit's: the reflexes' offsets are the hybrid's
targets minus the cpg's, sample by sample."""
from __future__ import annotations

import math

import numpy as np
import pytest

import hexcpg
from hexcpg.circuit.spec import with_leg_sensors
from hexcpg.core.errors import HexcpgError
from hexcpg.core.layout import LEGS
from hexcpg.control.feedback import GAIN_OWNER
from hexcpg.sim import resolve

BASE = dict(gait="tripod", video=False, viewer=False, warmup=2.0)
#: Reflexes with nothing of the circuit feedback (and no heading hold, which scales the hip targets), so
#: the offsets are measurable.
REFLEXES_ONLY = dict(controller="hybrid", load_feedback=0.0, support_gating=0.0, heading_gain=0.0)


def _walk(**kw):
    return hexcpg.walk(**{**BASE, **kw})


def test_cpg_is_todays_controller_and_zero_gains_are_the_cpg():
    default = _walk(duration=2.0).trajectory
    cpg = _walk(duration=2.0, controller="cpg").trajectory
    assert np.array_equal(default.qpos, cpg.qpos)
    closed = _walk(duration=2.0, mode="closed").trajectory
    off = dict(stumble_lift=0.0, stumble_retract=0.0, search_lift=0.0, search_retract=0.0, support_drop=0.0,
               climb_drop=0.0)
    hybrid = _walk(duration=2.0, **REFLEXES_ONLY, **off).trajectory
    assert hybrid.meta["mode"] == "closed"
    np.testing.assert_array_equal(hybrid.qpos, closed.qpos)


def _offsets(**kw):
    """(hybrid walk, its targets minus the open-loop cpg's) on the same arena."""
    h = _walk(**REFLEXES_ONLY, **kw)
    c = _walk(**{k: v for k, v in kw.items() if k not in GAIN_OWNER}, mode="closed")  # the cpg has no gains
    return h, h.trajectory.foot_target - c.trajectory.foot_target, h.trajectory.hip_target - c.trajectory.hip_target


def test_stumbling_correction_lifts_and_retracts_a_leg_that_strikes_a_step():
    # a 5 cm step is above the tripod's foot lift (3.5 cm) and reach: the front shins strike its face.
    # Only the stumbling correction acts here, so every offset is its own.
    # recorded at every physics step: a strike can last one 2 ms step
    rate = 500.0
    kw = dict(terrain="steps", terrain_start=0.3, step_height=0.05, steps=1, duration=6.0, sample_rate=rate)
    r, dfoot, dhip = _offsets(**kw, stumble_lift=0.01, stumble_retract=0.15, search_lift=0.0, search_retract=0.0,
                              support_drop=0.0, tip_stumble=0.0, climb_drop=0.0)
    cfg, tr = r.config.controller, r.trajectory
    assert sum(tr.meta["reflexes"]["stumble_corrections"].values()) >= 1
    corrected = 0
    for i, leg in enumerate(LEGS):
        active = dhip[:, i] < -1e-6
        starts = np.flatnonzero(active[1:] & ~active[:-1]) + 1
        for k in starts:
            # no correction without a strike: the shin was hit in this physics step or the one before
            assert tr.stumble[k - 1:k + 1, i].max() > cfg.stumble_force, (leg, tr.t[k])
            soon = slice(k, k + int(math.ceil(5 * cfg.reflex_tau * rate)) + 1)
            # within five time constants: the foot is up and the hip back by most of the gains
            assert dhip[soon, i].min() <= -0.8 * cfg.stumble_retract, (leg, tr.t[k])
            assert dfoot[soon, i].max() >= min(0.8 * cfg.stumble_lift, 0.02 - tr.foot_target[k, i] - 0.005), leg
            corrected += 1
        # and it clears: once the strikes stop, the offsets are gone within the hold and ten time constants
        hits = np.flatnonzero(tr.stumble[:, i] > cfg.stumble_force)
        if hits.size:
            settle = hits[-1] + int(math.ceil((cfg.stumble_hold + 10 * cfg.reflex_tau) * rate))
            assert np.abs(dhip[settle:, i]).max(initial=0.0) < 1e-3 * cfg.stumble_retract, leg
    assert corrected >= 1


def test_a_foot_tip_striking_a_face_in_mid_swing_is_a_stumble_and_the_body_pitches_up_to_it():
    # shins off (a force no strike reaches): only a swinging foot that left the ground and is
    # loaded again before its swing ends counts; while a front leg's correction acts, the rear
    # legs in stance raise their feet by climb_drop (and the front legs for a rear leg's)
    kw = dict(terrain="steps", terrain_start=0.3, step_height=0.045, steps=1, duration=8.0, sample_rate=500.0)
    r, dfoot, dhip = _offsets(**kw, stumble_force=1000.0, tip_stumble=5.0, stumble_lift=0.0, stumble_retract=0.1,
                              search_lift=0.0, search_retract=0.0, support_drop=0.0, climb_drop=0.03)
    cfg, tr = r.config.controller, r.trajectory
    assert sum(tr.meta["reflexes"]["stumble_corrections"].values()) >= 1
    starts_seen = 0
    for i, leg in enumerate(LEGS):
        active = dhip[:, i] < -1e-6
        for k in np.flatnonzero(active[1:] & ~active[:-1]) + 1:
            # a strike by the tip: loaded above tip_stumble in this physics step or the one before
            assert tr.grf[k - 1:k + 1, i].max() > cfg.tip_stumble, (leg, tr.t[k])
            starts_seen += 1
    assert starts_seen >= 1
    # the posture: while a front leg's correction holds, a rear leg in stance is raised by most of climb_drop
    front = (dhip[:, [0, 3]] < -0.5 * cfg.stumble_retract).any(axis=1)
    rear_up = (dfoot[:, [2, 5]] >= 0.8 * cfg.climb_drop).any(axis=1)
    assert rear_up.any() and front[rear_up].mean() > 0.5
    assert np.all(dfoot[:, [1, 4]] <= 1e-12)   # the middle legs keep their targets (stumble_lift 0)


def test_a_leg_over_a_gap_is_held_up_and_brought_back():
    kw = dict(terrain="gaps", terrain_start=0.4, gap_width=0.06, gap_spacing=0.5, field_length=1.0, duration=5.0)
    # only the retraction moves a foot here (no stumbling correction, no support by the neighbours)
    r, dfoot, dhip = _offsets(**kw, stumble_lift=0.0, stumble_retract=0.0, support_drop=0.0, climb_drop=0.0,
                              search_lift=0.02, search_retract=0.2)
    cfg, tr, arena = r.config.controller, r.trajectory, r.config.terrain
    searches = r.trajectory.meta["reflexes"]["retractions"]
    assert sum(searches.values()) >= 1
    seen = 0
    for i, leg in enumerate(LEGS):
        lifted = dfoot[:, i] >= 0.8 * cfg.search_lift - 1e-9
        for j in np.flatnonzero(lifted[1:] & ~lifted[:-1]) + 1:
            # a retraction began: was the foot over the pit, unloaded, in the time before it?
            back = max(j - int(round((cfg.search_delay + 5 * cfg.reflex_tau) * 100)), 0)
            over = arena.height_at(tr.foot_pos[back:j + 1, i, 0], tr.foot_pos[back:j + 1, i, 1]) < -0.1
            if over.any():
                assert tr.grf[back:j + 1, i].min() < cfg.ground_load, leg
                assert dhip[j:j + 10, i].min() <= -0.5 * cfg.search_retract, leg   # and brought back
                seen += 1
    assert seen >= 1, "no leg over the gap retracted"


def test_a_leg_without_ground_has_its_swinging_neighbours_set_their_feet_down():
    # support with no tilt gate: while a leg over the gap retracts, its front, rear and opposite
    # neighbours, if swinging, lower their feet by support_drop
    kw = dict(terrain="gaps", terrain_start=0.4, gap_width=0.06, gap_spacing=0.5, field_length=1.0, duration=5.0)
    r, dfoot, dhip = _offsets(**kw, stumble_lift=0.0, stumble_retract=0.0, search_lift=0.0, search_retract=0.0,
                              support_drop=0.03, support_tilt=0.0, climb_drop=0.0)
    cfg, tr = r.config.controller, r.trajectory
    assert sum(tr.meta["reflexes"]["retractions"].values()) >= 1
    lowered = dfoot <= -0.8 * cfg.support_drop
    assert lowered.any()
    assert np.all(dhip == 0.0)          # support moves no hip
    assert np.all(dfoot <= 1e-12)       # and lifts no foot


def test_load_feedback_delays_lift_off_as_the_threshold_crossing_predicts():
    # a constant load L on LF with weight w < 0 moves its leg neuron's switch-on from
    # A sin(theta) = thresh to A sin(theta) = thresh - w L: a later lift-off
    cfg = resolve(gait="tripod")
    circuit = hexcpg.make_circuit(**cfg.circuit)
    w, load = -0.02, 10.0
    fed = hexcpg.Circuit(with_leg_sensors(circuit.spec, "load", w), circuit.options, circuit.base_spec)
    th = circuit.options.get("thresh") or cfg.circuit["thresh"]
    amp = math.sqrt(circuit.spec.oscillator.mu)
    omega = circuit.omega
    lf = circuit.leg_index[0]

    def onsets(c, y0):
        sol = c.integrate(12.0, sample_rate=5000.0, y0=y0)
        y = sol.y[lf]
        rise = np.flatnonzero((np.diff(y[:-1]) <= 0) & (np.diff(y[1:]) > 0)) + 1
        return sol.t[rise][sol.t[rise] > 6.0]

    y_plain = circuit.initial_state()
    y_fed = np.concatenate([y_plain, np.zeros(6)])
    y_fed[fed.state_names.index("sensor.load_LF")] = load
    a, b = onsets(circuit, y_plain), onsets(fed, y_fed)
    n = min(len(a), len(b))
    delay = float(np.median(b[:n] - a[:n]))
    predicted = (math.asin((th - w * load) / amp) - math.asin(th / amp)) / omega
    assert delay > 0
    assert delay == pytest.approx(predicted, abs=2e-3)


def test_support_gating_holds_a_leg_down_until_its_neighbours_carry_the_body():
    # LF's neurons read LM's and RF's loads with weight w and a threshold raised by w * level:
    # with the neighbours carrying `level` together its switching is exactly the plain circuit's;
    # with them unloaded its input never reaches the raised threshold (0.548 + 1.5 > sqrt(mu) = 1.5)
    from hexcpg.circuit.spec import with_neighbour_loads
    from hexcpg.control.hybrid import NEIGHBOURS
    cfg = resolve(gait="tripod")
    circuit = hexcpg.make_circuit(**cfg.circuit)
    w, level = 0.1, 15.0
    gated = hexcpg.Circuit(with_neighbour_loads(circuit.spec, NEIGHBOURS, w, level), circuit.options, circuit.base_spec)
    assert NEIGHBOURS["LF"] == ("LM", "RF") and NEIGHBOURS["LM"] == ("LF", "LR", "RM")
    lf = circuit.leg_index[0]

    def lf_series(c, loads):
        y0 = np.zeros(c.n_states)
        y0[:circuit.n_states] = circuit.initial_state()
        for leg, value in loads.items():
            y0[c.state_names.index(f"sensor.load_{leg}")] = value
        return c.integrate(8.0, sample_rate=1000.0, y0=y0).y[lf]

    plain = lf_series(circuit, {})
    np.testing.assert_allclose(lf_series(gated, {"LM": 7.5, "RF": 7.5}), plain, atol=1e-4)  # solver tolerance
    held = lf_series(gated, {"LM": 0.0, "RF": 0.0})
    assert held[2000:].max() < 1e-6          # the drive never comes on: LF never swings
    assert plain[2000:].max() > 3.0


def test_load_feedback_on_the_robot_moves_the_swing_in_the_weights_direction():
    # excitation (w > 0) starts a loaded leg's swing earlier; inhibition (w < 0) can only delay it,
    # and on flat ground the tripod's feet are unloaded when their neurons switch, so it changes nothing
    plain = _walk(duration=6.0, mode="closed").trajectory
    no_reflex = dict(stumble_lift=0.0, stumble_retract=0.0, search_lift=0.0, search_retract=0.0, support_drop=0.0,
                     support_gating=0.0, climb_drop=0.0)

    def swing_starts(tr, i):
        d = np.diff(tr.hip_target[:, i])
        k = np.flatnonzero((d[:-1] <= 0) & (d[1:] > 0)) + 1
        return tr.t[k][tr.t[k] > 2.0]

    def shift(w):
        fed = _walk(duration=6.0, controller="hybrid", load_feedback=w, **no_reflex).trajectory
        out = []
        for i in range(6):
            a, b = swing_starts(plain, i), swing_starts(fed, i)
            n = min(len(a), len(b))
            out.append(float(np.median(b[:n] - a[:n])))
        return np.array(out)

    assert np.all(shift(0.1) <= 0.0) and shift(0.1).min() < 0.0
    assert np.all(shift(-0.2) >= 0.0)


def test_rules_walk_flat_ground_with_a_regular_emergent_gait():
    r = _walk(controller="rules", duration=12.0)
    g = r.analysis.gait
    assert r.summary["fell"] is False
    assert r.analysis.gait_class not in ("irregular", "standing"), r.analysis.gait_class
    assert r.summary["mean_forward_speed_m_s"] > 0.1
    assert r.summary["target_phases_deg"] == {}
    for leg in LEGS:
        assert g["legs"][leg]["touchdowns_per_cycle"] == pytest.approx(1.0, abs=0.2)
        assert g["legs"][leg]["phase_spread_deg"] < 10.0
    # (rule 1 itself, at every tick, is tested on the state machines in csrc/tests/test_core.c: the
    # hip targets here lag the virtual neurons by the 5 rad/s rate limit)


@pytest.mark.parametrize("bad, match", [
    (dict(controller="pid"), "controller must be one of cpg, hybrid, rules"),
    (dict(controller="rules", schedule="0:gait=tripod;2:gait=wave"), "need controller cpg"),
    (dict(controller="hybrid", stumble_force=-1.0), "stumble_force must satisfy"),
    (dict(controller="hybrid", mode="open"), "mode open needs a controller that reads no sensors"),
])
def test_bad_controller_input_is_one_line(bad, match):
    with pytest.raises(HexcpgError, match=match) as e:
        hexcpg.walk(**{**BASE, "duration": 1.0, **bad})
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("controller", ["hybrid", "rules"])
def test_a_controllers_run_folder_replays_and_has_its_viewer(tmp_path, controller):
    r = hexcpg.walk(**{**BASE, "duration": 3.0, "viewer": True}, controller=controller, out=tmp_path / "run")
    assert (tmp_path / "run" / "viewer.html").stat().st_size > 0
    from hexcpg.sim import load_config_file
    again = hexcpg.walk(**{**load_config_file(tmp_path / "run" / "config.toml"), "video": False, "viewer": False})
    assert again.config.controller == r.config.controller
    np.testing.assert_array_equal(again.trajectory.qpos, r.trajectory.qpos)


def test_the_tuning_record_names_the_hybrids_defaults():
    """docs/data/hybrid-gains.json records how the defaults were chosen; its
    "defaults" must be the code's, gain for gain."""
    import json
    from pathlib import Path

    from hexcpg.control.feedback import ControllerConfig
    record = json.loads((Path(__file__).parents[1] / "docs" / "data" / "hybrid-gains.json").read_text())
    code = ControllerConfig()
    assert record["defaults"] == {k: getattr(code, k) for k in record["defaults"]}


def test_the_ripple_walks_its_own_reflex_gains_on_the_seeds_robot_unless_they_are_given():
    """The ripple preset's hybrid gains are docs/data/hybrid-gains-ripple.json's, gain for gain; a hybrid
    ripple on the seed's robot takes them, a given gain wins, other gaits, controllers and bodies do not."""
    import json
    from pathlib import Path

    from hexcpg.control.feedback import ControllerConfig
    from hexcpg.sim import resolve
    from hexcpg.sim.presets import GAITS
    record = json.loads((Path(__file__).parents[1] / "docs" / "data" / "hybrid-gains-ripple.json").read_text())
    assert dict(GAITS["ripple"].hybrid_gains) == record["gains"]
    ripple = resolve(controller="hybrid", gait="ripple").controller
    assert {k: getattr(ripple, k) for k in record["gains"]} == record["gains"]
    assert resolve(controller="hybrid", gait="ripple", search_retract=0.2).controller.search_retract == 0.2
    default = ControllerConfig().search_retract
    assert resolve(controller="hybrid", gait="tripod").controller.search_retract == default
    assert resolve(controller="hybrid", gait="ripple", body="phantomx").controller.search_retract == default
    assert resolve(controller="cpg", gait="ripple").controller.controller == "cpg"   # (no hybrid gain set)


def test_the_wave_walks_its_see_saw_hold_and_tuned_reflexes_on_the_seeds_robot_unless_they_are_given():
    """The wave preset's hybrid gains (the see-saw hold and its 20 reflex gains tuned near a forward search)
    are docs/data/hybrid-gains-wave.json's, gain for gain; a hybrid wave on the seed's robot takes them, a
    given gain wins; the see-saw hold stays off for the other gaits and bodies."""
    import json
    from pathlib import Path

    from hexcpg.control.feedback import ControllerConfig
    from hexcpg.sim import resolve
    from hexcpg.sim.presets import GAITS
    record = json.loads((Path(__file__).parents[1] / "docs" / "data" / "hybrid-gains-wave.json").read_text())
    assert dict(GAITS["wave"].hybrid_gains) == record["gains"]
    wave = resolve(controller="hybrid", gait="wave").controller
    assert {k: getattr(wave, k) for k in record["gains"]} == record["gains"] and wave.seesaw_shift > 0
    assert resolve(controller="hybrid", gait="wave", seesaw_shift=0.0).controller.seesaw_shift == 0.0
    off = ControllerConfig().seesaw_shift
    assert off == 0.0
    for options in ({"gait": "tripod"}, {"gait": "ripple"}, {"gait": "wave", "body": "phantomx"}):
        assert resolve(controller="hybrid", **options).controller.seesaw_shift == off, options


def test_the_hybrid_ripple_lifts_its_feet_higher_over_the_same_lift_window_on_the_seeds_robot():
    """The ripple preset's hybrid mapping is docs/data/hybrid-gains-ripple.json's; a hybrid ripple on the
    seed's robot takes it (a given value wins; the cpg, other gaits and bodies keep the preset mapping).
    Its foot target leaves the slide's bottom at the same leg output as the preset's and reaches a
    higher target at the output's top, so the lift window stays and the lift grows."""
    import json
    from pathlib import Path

    from hexcpg.robot.config import RobotConfig
    from hexcpg.sim import resolve
    from hexcpg.sim.presets import GAITS
    record = json.loads((Path(__file__).parents[1] / "docs" / "data" / "hybrid-gains-ripple.json").read_text())
    assert dict(GAITS["ripple"].hybrid_mapping) == record["mapping"]
    hybrid = resolve(controller="hybrid", gait="ripple").mapping
    preset = resolve(controller="cpg", gait="ripple").mapping
    assert {k: getattr(hybrid, k) for k in record["mapping"]} == record["mapping"]
    assert preset.as_dict() == GAITS["ripple"].mapping
    assert resolve(controller="hybrid", gait="ripple", foot_scale=0.05).mapping.foot_scale == 0.05
    # phantomx's hybrid ripple takes not the seed robot's hybrid mapping but the preset with its body's own
    # ripple values, as its cpg does
    from hexcpg.robot.three_joint import PHANTOMX
    phantomx = resolve(controller="hybrid", gait="ripple", body="phantomx").mapping
    assert phantomx.as_dict() == {**preset.as_dict(), **{k: v for k, v in PHANTOMX.values_for("ripple").items()
                                                         if k in preset.as_dict()}}
    assert phantomx == resolve(controller="cpg", gait="ripple", body="phantomx").mapping
    assert resolve(controller="hybrid", gait="tripod").mapping.as_dict() == GAITS["tripod"].mapping
    bottom = -RobotConfig().foot_range

    def leaves_bottom(m) -> float:   # the leg output at which the foot target leaves the slide's bottom
        return (bottom - m.foot_offset) / m.foot_scale
    assert abs(leaves_bottom(hybrid) - leaves_bottom(preset)) < 0.01
    assert hybrid.foot_scale > preset.foot_scale
    # walked on flat ground it is still a ripple by its phase table, and its feet clear the ground higher
    # than with the preset's mapping from the same start
    kw = dict(gait="ripple", controller="hybrid", duration=20.0, seed=2, video=False, viewer=False)
    lifted = hexcpg.walk(**kw).analysis
    low = hexcpg.walk(**kw, foot_scale=preset.foot_scale, foot_offset=preset.foot_offset).analysis
    assert lifted.gait_class == "ripple", lifted.gait["class_distances_deg"]
    assert lifted.gait["support"]["foot_lift_m"] > low.gait["support"]["foot_lift_m"] + 0.005


def test_the_heading_hold_keeps_the_start_heading_and_leaves_a_commanded_turn_alone():
    kw = dict(gait="tripod", controller="hybrid", duration=10.0, video=False, viewer=False)
    # the tripod drifts a few degrees in 10 s on flat ground; with the hold every start phase drifts less
    drift = {g: np.array([abs(hexcpg.walk(**kw, seed=s, heading_gain=g, line_gain=0.0).trajectory.euler[-1, 2])
                          for s in range(6)]) for g in (0.0, 1.0)}
    assert np.all(drift[1.0] < drift[0.0]) and drift[1.0].mean() < 0.5 * drift[0.0].mean()
    # told to turn, the walk is the same whatever the gain: the hold is off
    turning = [hexcpg.walk(**{**kw, "duration": 4.0}, turn=0.3, heading_gain=g).trajectory for g in (0.0, 1.0)]
    np.testing.assert_array_equal(turning[0].qpos, turning[1].qpos)
    assert turning[0].euler[-1, 2] > 0.2   # and it did turn (left)


def test_the_line_hold_brings_the_walk_back_to_its_start_line():
    """With the heading hold alone a walk keeps its heading but not its line: the sideways drift
    of its first steps stays.  The line hold steers back to the line, so from every start phase
    the body stays closer to it over the walk's second half (20 s, flat ground)."""
    kw = dict(gait="tripod", controller="hybrid", duration=20.0, video=False, viewer=False)

    def off_line(seed: int, line_gain: float) -> float:
        t = hexcpg.walk(**kw, seed=seed, line_gain=line_gain).trajectory
        return float(np.abs(t.pos[t.t > 10.0, 1] - t.pos[0, 1]).max())
    off = {g: np.array([off_line(s, g) for s in range(4)]) for g in (0.0, 4.0)}
    assert np.all(off[4.0] < off[0.0]) and off[4.0].mean() < 0.6 * off[0.0].mean(), off
