/* Struct sizes for bindings' layout checks. */
#include "hx_abi.h"

#include "hx_cosim.h"

int hx_abi_version(void) { return HX_ABI_VERSION; }

size_t hx_sizeof(int which) {
    switch (which) {
        case HX_SIZEOF_TABLEAU: return sizeof(hx_tableau);
        case HX_SIZEOF_STATS: return sizeof(hx_stats);
        case HX_SIZEOF_NETWORK: return sizeof(hx_network);
        case HX_SIZEOF_HOPF_PAR: return sizeof(hx_hopf_par);
        case HX_SIZEOF_SHIFT_PAR: return sizeof(hx_shift_par);
        case HX_SIZEOF_THRESH_PAR: return sizeof(hx_thresh_par);
        case HX_SIZEOF_LEG_MAPPING: return sizeof(hx_leg_mapping);
        case HX_SIZEOF_JOINT_LIMITS: return sizeof(hx_joint_limits);
        case HX_SIZEOF_REFLEX_PAR: return sizeof(hx_reflex_par);
        case HX_SIZEOF_RULES_PAR: return sizeof(hx_rules_par);
        case HX_SIZEOF_LEG_SENSORS: return sizeof(hx_leg_sensors);
        case HX_SIZEOF_LOOP_PARTS: return sizeof(hx_loop_parts);
        default: return 0;
    }
}
