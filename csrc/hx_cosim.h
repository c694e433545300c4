/* hexcpg C core: the co-simulation loop (circuit, controller and physics
 * advanced together, one physics step at a time, with no Python per step). */
#ifndef HX_COSIM_H
#define HX_COSIM_H

#include "hx_control.h"
#include "hx_feedback.h"

#ifdef __cplusplus
extern "C" {
#endif

/* MuJoCo's mj_step, passed in as a pointer so the core has no link-time
 * dependency on MuJoCo. */
typedef void (*hx_physics_step_fn)(const void *model, void *data);

/* Closed loop for n_steps physics steps from physics time t0: at each step
 * advance the circuit to the step's time, write the targets into ctrl (the
 * physics' control buffer), step the physics, and add the actuators'
 * mechanical work sum |force * velocity| * dt to *work.  qpos (nq values,
 * may be NULL) is checked after every step: a non-finite value stops the
 * loop with HX_ERR_NONFINITE and *t_fail the time of that step.
 * Returns HX_OK or the solver's error code (then *t_fail is set). */
/* Sensor inputs of a circuit: before each step, state slot slot[i] is set
 * to *src[i] * scale[i] (src points into the physics' sensordata or qpos). */
typedef struct {
    int n;
    const int *slot;
    const double *const *src;
    const double *scale;
    double *values; /* n doubles of scratch */
} hx_sensing;

/* hx_closed_loop with sensor inputs (sense may be NULL: none). */
int hx_closed_loop_sensed(hx_network_stepper *st, hx_controller *c, hx_physics_step_fn step,
                          const void *model, void *data, double *ctrl, const double *act_force,
                          const double *act_vel, int n_act, const double *qpos, int nq,
                          double t0, double dt, int n_steps, double *work, double *t_fail,
                          const hx_sensing *sense);

/* What one closed loop steps: the circuit (stepper) or the rule-based legs
 * (rules), exactly one of them; the mapping (controller); optionally the
 * circuit's sensor inputs (sense) and the reflexes (reflex, with the joint
 * limits it clamps to: lo/hi = {hip, foot}). */
typedef struct {
    hx_network_stepper *stepper;
    hx_rules *rules;
    hx_controller *controller;
    const hx_sensing *sense;
    hx_reflex *reflex;
    double lo[2], hi[2];
} hx_loop_parts;

int hx_closed_loop_parts(const hx_loop_parts *parts, hx_physics_step_fn step, const void *model, void *data,
                         double *ctrl, const double *act_force, const double *act_vel, int n_act,
                         const double *qpos, int nq, double t0, double dt, int n_steps, double *work,
                         double *t_fail);

int hx_closed_loop(hx_network_stepper *st, hx_controller *c, hx_physics_step_fn step,
                   const void *model, void *data, double *ctrl, const double *act_force,
                   const double *act_vel, int n_act, const double *qpos, int nq,
                   double t0, double dt, int n_steps, double *work, double *t_fail);

#ifdef __cplusplus
}
#endif
#endif
