/* The co-simulation loop. */
#include "hx_cosim.h"

#include <math.h>

int hx_closed_loop(hx_network_stepper *st, hx_controller *c, hx_physics_step_fn step,
                   const void *model, void *data, double *ctrl, const double *act_force,
                   const double *act_vel, int n_act, const double *qpos, int nq,
                   double t0, double dt, int n_steps, double *work, double *t_fail) {
    for (int k = 0; k < n_steps; ++k) {
        double t = t0 + (double)k * dt;
        int rc = hx_stepper_advance(st, t, NULL, 0, NULL);
        if (rc != HX_OK) {
            hx_stats s;
            hx_stepper_stats(st, &s);
            *t_fail = s.t_fail;
            return rc;
        }
        hx_controller_targets(c, hx_stepper_state(st), dt, ctrl);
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
