/* The co-simulation loop. */
#include "hx_cosim.h"

#include <math.h>

int hx_closed_loop(hx_network_stepper *st, hx_controller *c, hx_physics_step_fn step,
                   const void *model, void *data, double *ctrl, const double *act_force,
                   const double *act_vel, int n_act, const double *qpos, int nq,
                   double t0, double dt, int n_steps, double *work, double *t_fail) {
    return hx_closed_loop_sensed(st, c, step, model, data, ctrl, act_force, act_vel, n_act, qpos, nq,
                                 t0, dt, n_steps, work, t_fail, NULL);
}

int hx_closed_loop_sensed(hx_network_stepper *st, hx_controller *c, hx_physics_step_fn step,
                          const void *model, void *data, double *ctrl, const double *act_force,
                          const double *act_vel, int n_act, const double *qpos, int nq,
                          double t0, double dt, int n_steps, double *work, double *t_fail,
                          const hx_sensing *sense) {
    hx_loop_parts parts = {st, NULL, c, sense, NULL, {0.0, 0.0}, {0.0, 0.0}};
    return hx_closed_loop_parts(&parts, step, model, data, ctrl, act_force, act_vel, n_act, qpos, nq, t0, dt,
                                n_steps, work, t_fail);
}

int hx_closed_loop_parts(const hx_loop_parts *parts, hx_physics_step_fn step, const void *model, void *data,
                         double *ctrl, const double *act_force, const double *act_vel, int n_act,
                         const double *qpos, int nq, double t0, double dt, int n_steps, double *work,
                         double *t_fail) {
    hx_network_stepper *st = parts->stepper;
    const hx_sensing *sense = parts->sense;
    if ((st == NULL) == (parts->rules == NULL) || !parts->controller) return HX_ERR_BAD_ARGUMENT;
    /* Time from the walk's global step index where t0 is a whole number of
     * steps (as the recorder's chunks are): t0 + k dt would round
     * differently for each chunking, so the circuit, and through the
     * feedback the walk, would depend on how often it is recorded. */
    const long long k_first = llround(t0 / dt);
    const int on_grid = fabs((double)k_first * dt - t0) <= 1e-9 * fmax(1.0, fabs(t0));
    for (int k = 0; k < n_steps; ++k) {
        double t = on_grid ? (double)(k_first + k) * dt : t0 + (double)k * dt;
        const double *y;
        if (st) {
            if (sense && sense->n > 0) {  /* what the physics senses now feeds the circuit up to t */
                for (int i = 0; i < sense->n; ++i) sense->values[i] = *sense->src[i] * sense->scale[i];
                hx_stepper_set_slots(st, sense->n, sense->slot, sense->values);
            }
            int rc = hx_stepper_advance(st, t, NULL, 0, NULL);
            if (rc != HX_OK) {
                hx_stats s;
                hx_stepper_stats(st, &s);
                *t_fail = s.t_fail;
                return rc;
            }
            y = hx_stepper_state(st);
        } else {
            /* the rules' state at t: the first tick of a walk is its start */
            y = t > 0.0 ? hx_rules_step(parts->rules, dt) : hx_rules_state(parts->rules);
        }
        hx_controller_targets(parts->controller, y, dt, ctrl);
        if (parts->reflex) hx_reflex_apply(parts->reflex, y, dt, parts->lo, parts->hi, ctrl);
        step(model, data);
        double p = 0.0;
        for (int a = 0; a < n_act; ++a) p += fabs(act_force[a] * act_vel[a]);
        *work += p * dt;
        for (int i = 0; qpos && i < nq; ++i) {
            if (!isfinite(qpos[i])) {
                *t_fail = t + dt;
                return HX_ERR_NONFINITE;
            }
        }
    }
    return HX_OK;
}
