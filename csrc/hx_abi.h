/* hexcpg C core: what a binding checks at load time. */
#ifndef HX_ABI_H
#define HX_ABI_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped whenever a public struct or signature changes. */
#define HX_ABI_VERSION 7

enum {
    HX_SIZEOF_TABLEAU = 0, HX_SIZEOF_STATS, HX_SIZEOF_NETWORK, HX_SIZEOF_HOPF_PAR,
    HX_SIZEOF_SHIFT_PAR, HX_SIZEOF_THRESH_PAR, HX_SIZEOF_LEG_MAPPING, HX_SIZEOF_JOINT_LIMITS,
    HX_SIZEOF_REFLEX_PAR, HX_SIZEOF_RULES_PAR, HX_SIZEOF_LEG_SENSORS, HX_SIZEOF_LOOP_PARTS,
    HX_SIZEOF_COUNT
};

int hx_abi_version(void);
/* sizeof the struct named by an HX_SIZEOF_* value; 0 for an unknown one. */
size_t hx_sizeof(int which);

#ifdef __cplusplus
}
#endif
#endif
