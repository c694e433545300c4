/* The layout of every public struct, by name, for bindings' load-time checks:
 * each struct's sizeof, then each field's offset and size (offsetof), so a
 * binding compares field by field and names the first that differs. */
#include "hx_abi.h"

#include "hx_cosim.h"
#include "hx_ik.h"
#include "hx_step.h"

int hx_abi_version(void) { return HX_ABI_VERSION; }

#define STRUCT(T) {#T, "", 0, sizeof(T)}
#define FIELD(T, f) {#T, #f, offsetof(T, f), sizeof(((T *)0)->f)}

static const hx_abi_field FIELDS[] = {
    STRUCT(hx_tableau), FIELD(hx_tableau, name), FIELD(hx_tableau, stages), FIELD(hx_tableau, order),
    FIELD(hx_tableau, error_order), FIELD(hx_tableau, c), FIELD(hx_tableau, a), FIELD(hx_tableau, b),
    FIELD(hx_tableau, e), FIELD(hx_tableau, dense_order), FIELD(hx_tableau, dense_degree),
    FIELD(hx_tableau, dense),

    STRUCT(hx_stats), FIELD(hx_stats, nfev), FIELD(hx_stats, n_accepted), FIELD(hx_stats, n_rejected),
    FIELD(hx_stats, n_switches), FIELD(hx_stats, t_fail), FIELD(hx_stats, sample_absmax),

    STRUCT(hx_hopf_par), FIELD(hx_hopf_par, alpha), FIELD(hx_hopf_par, mu), FIELD(hx_hopf_par, omega),
    FIELD(hx_hopf_par, cx), FIELD(hx_hopf_par, cy),
    STRUCT(hx_shift_par), FIELD(hx_shift_par, tau), FIELD(hx_shift_par, k),
    STRUCT(hx_thresh_par), FIELD(hx_thresh_par, tau), FIELD(hx_thresh_par, gain), FIELD(hx_thresh_par, thresh),
    FIELD(hx_thresh_par, bias),

    STRUCT(hx_network), FIELD(hx_network, n_states), FIELD(hx_network, n_hopf), FIELD(hx_network, hopf_idx),
    FIELD(hx_network, hopf_par), FIELD(hx_network, n_shift), FIELD(hx_network, shift_idx),
    FIELD(hx_network, shift_par), FIELD(hx_network, n_thresh), FIELD(hx_network, thresh_idx),
    FIELD(hx_network, thresh_par), FIELD(hx_network, in_ptr), FIELD(hx_network, in_src), FIELD(hx_network, in_w),

    STRUCT(hx_leg_mapping), FIELD(hx_leg_mapping, hip_scale), FIELD(hx_leg_mapping, hip_offset),
    FIELD(hx_leg_mapping, foot_scale), FIELD(hx_leg_mapping, foot_offset),
    STRUCT(hx_joint_limits), FIELD(hx_joint_limits, hip_lo), FIELD(hx_joint_limits, hip_hi),
    FIELD(hx_joint_limits, foot_lo), FIELD(hx_joint_limits, foot_hi), FIELD(hx_joint_limits, hip_rate),

    STRUCT(hx_reflex_par), FIELD(hx_reflex_par, stumble_force), FIELD(hx_reflex_par, stumble_lift),
    FIELD(hx_reflex_par, stumble_retract), FIELD(hx_reflex_par, stumble_hold), FIELD(hx_reflex_par, ground_load),
    FIELD(hx_reflex_par, search_delay), FIELD(hx_reflex_par, search_lift), FIELD(hx_reflex_par, search_retract),
    FIELD(hx_reflex_par, search_hold), FIELD(hx_reflex_par, extend_tol), FIELD(hx_reflex_par, support_drop),
    FIELD(hx_reflex_par, support_tilt), FIELD(hx_reflex_par, smooth_tau), FIELD(hx_reflex_par, climb_drop),
    FIELD(hx_reflex_par, tip_stumble), FIELD(hx_reflex_par, heading_gain), FIELD(hx_reflex_par, line_gain),
    FIELD(hx_reflex_par, seesaw_tilt), FIELD(hx_reflex_par, seesaw_shift),

    STRUCT(hx_rules_par), FIELD(hx_rules_par, tau), FIELD(hx_rules_par, gain), FIELD(hx_rules_par, y_aep),
    FIELD(hx_rules_par, y_pep), FIELD(hx_rules_par, p_min), FIELD(hx_rules_par, w2), FIELD(hx_rules_par, w2c),
    FIELD(hx_rules_par, w3), FIELD(hx_rules_par, w3c), FIELD(hx_rules_par, early), FIELD(hx_rules_par, late),
    FIELD(hx_rules_par, contra1), FIELD(hx_rules_par, foot_amp), FIELD(hx_rules_par, foot_tau),
    FIELD(hx_rules_par, touch_load),

    STRUCT(hx_body_layout), FIELD(hx_body_layout, n_legs), FIELD(hx_body_layout, side),
    FIELD(hx_body_layout, anterior), FIELD(hx_body_layout, posterior), FIELD(hx_body_layout, contralateral),

    STRUCT(hx_leg_sensors), FIELD(hx_leg_sensors, load), FIELD(hx_leg_sensors, shin), FIELD(hx_leg_sensors, foot),
    FIELD(hx_leg_sensors, body_quat), FIELD(hx_leg_sensors, body_pos),

    STRUCT(hx_sensing), FIELD(hx_sensing, n), FIELD(hx_sensing, slot), FIELD(hx_sensing, src),
    FIELD(hx_sensing, scale), FIELD(hx_sensing, values),

    STRUCT(hx_loop_parts), FIELD(hx_loop_parts, stepper), FIELD(hx_loop_parts, rules),
    FIELD(hx_loop_parts, controller), FIELD(hx_loop_parts, sense), FIELD(hx_loop_parts, reflex),
    FIELD(hx_loop_parts, lo), FIELD(hx_loop_parts, hi),

    STRUCT(hx_step_ctx), FIELD(hx_step_ctx, t), FIELD(hx_step_ctx, dt), FIELD(hx_step_ctx, y),
    FIELD(hx_step_ctx, ctrl), FIELD(hx_step_ctx, t_fail),
    STRUCT(hx_stage), FIELD(hx_stage, run), FIELD(hx_stage, self),
    STRUCT(hx_circuit_stage), FIELD(hx_circuit_stage, stepper), FIELD(hx_circuit_stage, sense),
    STRUCT(hx_reflex_stage), FIELD(hx_reflex_stage, reflex), FIELD(hx_reflex_stage, lo), FIELD(hx_reflex_stage, hi),

    STRUCT(hx_leg_ik), FIELD(hx_leg_ik, coxa_length), FIELD(hx_leg_ik, femur_length), FIELD(hx_leg_ik, tibia_length),
    FIELD(hx_leg_ik, stance_width), FIELD(hx_leg_ik, body_height), FIELD(hx_leg_ik, stride_gain),
    FIELD(hx_leg_ik, lift_gain), FIELD(hx_leg_ik, foot_lo), FIELD(hx_leg_ik, mount), FIELD(hx_leg_ik, x0),
    FIELD(hx_leg_ik, lo), FIELD(hx_leg_ik, hi), FIELD(hx_leg_ik, femur_z), FIELD(hx_leg_ik, offset),
    STRUCT(hx_ik_stage), FIELD(hx_ik_stage, n_legs), FIELD(hx_ik_stage, legs), FIELD(hx_ik_stage, rate),
    FIELD(hx_ik_stage, out), FIELD(hx_ik_stage, prev), FIELD(hx_ik_stage, first),
    FIELD(hx_ik_stage, qpos), FIELD(hx_ik_stage, q_adr), FIELD(hx_ik_stage, measured),

    STRUCT(hx_recorder), FIELD(hx_recorder, stages), FIELD(hx_recorder, n_stages), FIELD(hx_recorder, step),
    FIELD(hx_recorder, model), FIELD(hx_recorder, data), FIELD(hx_recorder, ctrl), FIELD(hx_recorder, n_ctrl),
    FIELD(hx_recorder, act_force), FIELD(hx_recorder, act_vel), FIELD(hx_recorder, n_act), FIELD(hx_recorder, qpos),
    FIELD(hx_recorder, nq), FIELD(hx_recorder, qvel), FIELD(hx_recorder, nv), FIELD(hx_recorder, sens),
    FIELD(hx_recorder, ns), FIELD(hx_recorder, dt), FIELD(hx_recorder, every), FIELD(hx_recorder, work),
    FIELD(hx_recorder, t_fail), FIELD(hx_recorder, out_qpos), FIELD(hx_recorder, out_qvel),
    FIELD(hx_recorder, out_sens), FIELD(hx_recorder, out_ctrl), FIELD(hx_recorder, out_work), FIELD(hx_recorder, done),
    STRUCT(hx_steering), FIELD(hx_steering, hopf), FIELD(hx_steering, shift), FIELD(hx_steering, n_shift),
    FIELD(hx_steering, lag), FIELD(hx_steering, thresh), FIELD(hx_steering, n_legs), FIELD(hx_steering, leg_row),
    FIELD(hx_steering, leg_side), FIELD(hx_steering, base_gain), FIELD(hx_steering, base_bias),
    FIELD(hx_steering, swing),
    STRUCT(hx_body_reader), FIELD(hx_body_reader, qpos), FIELD(hx_body_reader, qvel), FIELD(hx_body_reader, sens),
    FIELD(hx_body_reader, n_legs), FIELD(hx_body_reader, touch), FIELD(hx_body_reader, tip),
    FIELD(hx_body_reader, leg_qpos), FIELD(hx_body_reader, torso), FIELD(hx_body_reader, tip_radius),
    FIELD(hx_body_reader, contact_force), FIELD(hx_body_reader, contact_clearance), FIELD(hx_body_reader, y),
    FIELD(hx_body_reader, osc_x), FIELD(hx_body_reader, osc_y), FIELD(hx_body_reader, hopf),
};

const hx_abi_field *hx_abi_fields(int *count) {
    *count = (int)(sizeof FIELDS / sizeof FIELDS[0]);
    return FIELDS;
}
