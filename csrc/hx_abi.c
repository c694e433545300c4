/* Struct sizes for bindings' layout checks. */
#include "hx_abi.h"

#include "hx_control.h"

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
        default: return 0;
    }
}
