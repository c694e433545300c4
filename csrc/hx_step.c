/* The step API's per-period parts (hx_step.h). */
#include "hx_step.h"

#include <math.h>

int hx_recorder_run(hx_recorder *r, double t0, int row, int n_samples) {
    if (!r || row < 0) return HX_ERR_BAD_ARGUMENT;
    const size_t i = (size_t)row;
    return hx_closed_loop_recorded(r->stages, r->n_stages, r->step, r->model, r->data, r->ctrl, r->n_ctrl,
                                   r->act_force, r->act_vel, r->n_act, r->qpos, r->nq, r->qvel, r->nv, r->sens,
                                   r->ns, t0, r->dt, r->every, n_samples, r->work, r->t_fail,
                                   r->out_qpos + i * (size_t)r->nq, r->out_qvel + i * (size_t)r->nv,
                                   r->out_sens + i * (size_t)r->ns, r->out_ctrl + i * (size_t)r->n_ctrl,
                                   r->out_work + i, &r->done);
}

void hx_steer(const hx_steering *s, int set_freq, double omega, const double *tau, const double *k,
              int set_turn, double f_left, double f_right) {
    if (set_freq) {
        s->hopf[0].omega = omega;
        if (s->lag && tau && k) {
            for (int i = 0; i < s->n_shift; ++i) {
                s->shift[i].tau = tau[s->lag[i]];
                s->shift[i].k = k[s->lag[i]];
            }
        }
    }
    if (set_turn) {
        for (int i = 0; i < s->n_legs; ++i) {
            const double f = s->leg_side[i] == 1 ? f_left : (s->leg_side[i] == 2 ? f_right : 1.0);
            const double g = s->base_gain[i];
            hx_thresh_par *p = &s->thresh[s->leg_row[i]];
            p->gain = g * f;
            p->bias = s->base_bias[i] + g * (1.0 - f) * s->swing[i];
        }
    }
}

/* Python's min(1.0, max(-1.0, v)), NaN included (it gives -1) */
static double clip_unit(double v) {
    const double m = v > -1.0 ? v : -1.0;
    return m < 1.0 ? m : 1.0;
}

void hx_read_body(const hx_body_reader *r, const double *ground, double *out) {
    const double *q = r->qpos, *v = r->qvel, *s = r->sens;
    const double w = q[3], x = q[4], y = q[5], z = q[6];
    out[0] = q[0];
    out[1] = q[1];
    out[2] = q[2];
    /* ZYX angles, the trajectory's formula (hexcpg.sim.record) term for term */
    out[3] = atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
    out[4] = asin(clip_unit(2 * (w * y - z * x)));
    out[5] = atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
    for (int i = 0; i < 6; ++i) out[6 + i] = v[i];
    out[12] = r->y ? atan2(r->y[r->osc_y] - r->hopf[0].cy, r->y[r->osc_x] - r->hopf[0].cx) : NAN;
    out[13] = s[r->torso];
    const int n = r->n_legs;
    double *contact = out + HX_READ_HEAD;
    for (int i = 0; i < n; ++i) {
        const double clearance = s[r->tip[i] + 2] - r->tip_radius - (ground ? ground[i] : 0.0);
        contact[i] = (s[r->touch[i]] > r->contact_force) || (clearance < r->contact_clearance);
    }
    if (r->leg_qpos)
        for (int i = 0; i < 2 * n; ++i) out[HX_READ_HEAD + n + i] = q[r->leg_qpos[i]];
}
