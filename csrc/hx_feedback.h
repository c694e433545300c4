/* hexcpg C core: sensory feedback and the rule-based legs, run inside the
 * co-simulation loop.
 *
 * hx_reflex  acts on the joint targets after the mapping (the hybrid
 *            controller): stumbling correction and leg retraction.
 * hx_rules   replaces the circuit: a swing/stance state machine per leg coupled
 *            by Walknet's coordination rules 1-3, whose virtual leg neurons
 *            go through the same mapping (hx_controller).
 *
 * Swing and stance follow the leg neuron: it rises (swing: the hip moves
 * forward and the foot lifts) while its drive is on and decays (stance)
 * otherwise.  "Back" is the direction the hip moves in stance.
 */
#ifndef HX_FEEDBACK_H
#define HX_FEEDBACK_H

#ifdef __cplusplus
extern "C" {
#endif

/* The body's layout (from hexcpg's body model; nothing about the body is
 * compiled in): per leg i in the body's leg order, side[i] +1 left / -1
 * right, and the index of the leg in front of it (anterior), behind it
 * (posterior) and across from it (contralateral), -1 where there is none.
 * The arrays are copied by the constructors below. */
typedef struct {
    int n_legs;
    const int *side, *anterior, *posterior, *contralateral;
} hx_body_layout;

/* Where each leg's signals are read, once per physics step: pointers into
 * the physics' data (the foot's normal load [N], the shin's contact force
 * [N], the foot slide's position [m]), n_legs each. */
typedef struct {
    const double *const *load;
    const double *const *shin;
    const double *const *foot;
    const double *body_quat;  /* the body's orientation (w, x, y, z) */
    const double *body_pos;   /* the body's position (x, y, z) in the world; NULL: no line hold */
} hx_leg_sensors;

/* Gains of the reflexes.  Stumbling correction: a shin force above
 * stumble_force while the leg swings lifts the foot by stumble_lift [m] and
 * moves the hip back by stumble_retract [rad] until stumble_hold [s] after
 * the last strike; with tip_stumble > 0 [N], so does a swinging foot that
 * has left the ground (load below half of it) and is loaded above it again
 * before its swing ends while its foot target is still more than extend_tol
 * above the stance level the swing lifted from (its tip struck a face or a
 * block's top; a touchdown at the stance level, as on flat ground, is none).  Leg retraction: a stance leg whose foot has not carried
 * ground_load [N] since its stance began, although its foot target has
 * stopped descending and the foot stands within extend_tol [m] of it (it
 * reached down to where the ground should be), is, after search_delay [s]
 * of that, held up by search_lift
 * [m] and brought back by search_retract [rad] for search_hold [s], then
 * set down again (once per stance: then the leg takes what it finds).  Support: while a leg retracts and the body tilts (roll
 * or pitch) more than support_tilt [rad], its swinging neighbours (front,
 * rear and opposite, from the body layout) lower their feet
 * by support_drop [m], so they land and carry the body the missing leg
 * would have.  Climbing posture: while a front leg's stumbling correction
 * acts, the rear legs in stance raise their foot targets by climb_drop [m]
 * (and while a rear leg's acts, the front legs in stance do), to pitch the
 * body about its other stance legs and lift the stumbling leg's hip; while
 * a front and a rear leg's corrections act at once, neither posture does.
 * Heading hold: each hip target is scaled by 1 + s heading_gain (yaw - yaw0)
 * (s = the leg's side: +1 left, -1 right; the factor clamped to [0, 2]), yaw0 the body's heading at the first call, so a
 * walk that has turned left lengthens its left strokes, shortens its right
 * ones and turns back.  Line hold: with line_gain > 0 the heading kept
 * is turned back towards the start line, so the error is
 * (yaw - yaw0) + atan(line_gain d), d the body's distance left of the line
 * through its first position along yaw0 (needs body_pos): a walk pushed
 * sideways, or one that walked off at an angle before turning back, returns
 * to its line instead of walking parallel to it.  See-saw hold: while the body's pitch, low-passed with a
 * time constant of HX_SEESAW_TAU, is tail down by more than seesaw_tilt [rad], the middle legs (those with
 * a front and a rear neighbour) move their hips back by seesaw_shift [rad] (0: off), so their feet stand
 * behind the body centre and the body tips onto its front feet instead of dropping its tail (a wave's rear
 * legs over a gap).  Offsets follow their goals with time constant smooth_tau [s] (no jumps in the
 * targets). */
typedef struct {
    double stumble_force, stumble_lift, stumble_retract, stumble_hold;
    double ground_load, search_delay, search_lift, search_retract, search_hold, extend_tol;
    double support_drop, support_tilt, smooth_tau, climb_drop, tip_stumble;
    double heading_gain, line_gain, seesaw_tilt, seesaw_shift;
} hx_reflex_par;

/* The see-saw hold's low-pass time constant [s]: longer than a stride's rocking. */
#define HX_SEESAW_TAU 0.3

typedef struct hx_reflex hx_reflex;  /* opaque */

/* leg_idx: the body's n_legs state indices of the leg neurons (copied);
 * the sensors' pointer arrays must outlive the handle. NULL on bad arguments. */
hx_reflex *hx_reflex_new(const hx_body_layout *body, const int *leg_idx, const hx_reflex_par *par,
                         const hx_leg_sensors *sensors);
void hx_reflex_free(hx_reflex *r);
void hx_reflex_reset(hx_reflex *r);
/* Add the reflexes' offsets to ctrl ([hip x n_legs, foot x n_legs]) from
 * the state y and the sensors; limits clamp the result. */
void hx_reflex_apply(hx_reflex *r, const double *y, double dt, const double *lo, const double *hi, double *ctrl);
/* Per leg: bit 1 while a stumbling correction acts, bit 2 while a
 * retraction acts, bit 4 while it supports a retracting neighbour, bit 8
 * while it holds the climbing posture. */
void hx_reflex_active(const hx_reflex *r, int *flags);
/* Per leg: how many times each reflex has triggered since the reset. */
void hx_reflex_counts(const hx_reflex *r, long *stumbles, long *searches);

/* The rule-based legs.  Each leg's virtual neuron y follows
 * dy/dt = (-y + gain*swing)/tau; a swing ends when y reaches y_aep, and a
 * stance leg lifts off once its stance progress p = (y_aep - y)/(y_aep - y_pep)
 * reaches max(p_min, 1 - excitation) unless rule 1 blocks it:
 *   rule 1: a swinging posterior (or, with contra1, contralateral) neighbour blocks lift-off;
 *   rule 2: a posterior neighbour in early stance (p < early) adds w2
 *           (a contralateral one w2c);
 *   rule 3: an anterior neighbour in late stance (p > late) adds
 *           w3 * (p - late) / (1 - late) (a contralateral one w3c x that).
 * A swing also ends at touchdown: once past half its stroke, a foot loaded
 * above touch_load [N] starts its stance (0: never).  The foot signal s
 * relaxes towards +foot_amp in swing and -foot_amp in stance with time
 * constant foot_tau [s]. */
typedef struct {
    double tau, gain, y_aep, y_pep, p_min;
    double w2, w2c, w3, w3c, early, late, contra1;
    double foot_amp, foot_tau, touch_load;
} hx_rules_par;

typedef struct hx_rules hx_rules;  /* opaque */

/* Legs in the body layout's order, neighbours from it.  State layout:
 * [y x n_legs, s x n_legs].  load: n_legs pointers to the feet's loads (may
 * be NULL: no touchdown ends a swing); they must outlive the handle. */
hx_rules *hx_rules_new(const hx_body_layout *body, const hx_rules_par *par, const double *y0,
                       const double *const *load);
void hx_rules_free(hx_rules *r);
/* Advance by dt and return the state (2 n_legs values). */
const double *hx_rules_step(hx_rules *r, double dt);
const double *hx_rules_state(const hx_rules *r);
/* 1 for each leg in swing. */
void hx_rules_swing(const hx_rules *r, int *swing);

#ifdef __cplusplus
}
#endif
#endif
