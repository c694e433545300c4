/* hexcpg C core: what a binding checks at load time. */
#ifndef HX_ABI_H
#define HX_ABI_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped whenever a public struct or signature changes.  It is written in
 * one place, the binding's ABI_VERSION (src/hexcpg/core/native.py), which
 * setup.py and csrc/Makefile pass to the compiler: the Python code states
 * the version its signatures were written for, and a library built for
 * another one is refused. */
#ifndef HX_ABI_VERSION
#error "HX_ABI_VERSION is not defined: build with setup.py or csrc/Makefile (they read it from native.py)"
#endif

/* One row of the layout table: a struct's sizeof (field "") or one of its
 * fields' offset and size. */
typedef struct {
    const char *type;
    const char *field;
    size_t offset;
    size_t size;
} hx_abi_field;

int hx_abi_version(void);
/* The layout of every public struct: rows of hx_abi_field, *count of them. */
const hx_abi_field *hx_abi_fields(int *count);

#ifdef __cplusplus
}
#endif
#endif
