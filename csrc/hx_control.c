/* Joint targets from neuron outputs, and the co-simulation loop. */
#include "hx_control.h"

#include <math.h>

static double clampd(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

void hx_controller_targets(hx_controller *c, const double *y, double dt, double *ctrl) {
    const int L = c->n_legs, n = c->n_states;
    for (int i = 0; i < L; ++i) {
        double hip = clampd(c->hip_scale[i] * (y[c->leg_idx[i]] - c->hip_offset[i]), c->hip_lo, c->hip_hi);
        if (c->has_prev && c->hip_rate > 0.0 && dt > 0.0) {
            double lim = c->hip_rate * dt, d = hip - c->prev_hip[i];
            hip = c->prev_hip[i] + clampd(d, -lim, lim);
        }
        c->prev_hip[i] = hip;
        double out = 0.0;
        const double *w = c->out_w + (size_t)i * n;
        for (int j = 0; j < n; ++j) out += w[j] * y[j];
        ctrl[i] = hip;
        ctrl[L + i] = clampd(c->foot_offset[i] + c->foot_scale[i] * out, c->foot_lo, c->foot_hi);
    }
    c->has_prev = 1;
}

void hx_controller_map(hx_controller *c, int n_steps, const double *Y, double dt, double *ctrl) {
    for (int k = 0; k < n_steps; ++k)
        hx_controller_targets(c, Y + (size_t)k * c->n_states, dt, ctrl + (size_t)k * 2 * c->n_legs);
}

int hx_closed_loop(hx_network_stepper *st, hx_controller *c, hx_physics_step_fn step,
                   const void *model, void *data, double *ctrl, const double *act_force,
                   const double *act_vel, int n_act, double t0, double dt, int n_steps,
                   double *work, double *t_fail) {
    for (int k = 0; k < n_steps; ++k) {
        double t = t0 + (double)k * dt;
        int rc = hx_stepper_advance(st, t, NULL, 0, NULL);
        if (rc != HX_OK) {
            hx_stepper_stats(st, (long[4]){0}, t_fail);
            return rc;
        }
        hx_controller_targets(c, hx_stepper_state(st), dt, ctrl);
        step(model, data);
        double p = 0.0;
        for (int a = 0; a < n_act; ++a) p += fabs(act_force[a] * act_vel[a]);
        *work += p * dt;
    }
    return HX_OK;
}
