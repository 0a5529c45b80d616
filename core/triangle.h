/* triangle: the ray-triangle tests behind Xrti 1.0's variants, each in its own file. The variant
 * <name> of spec/variants.toml is the function xrti1_<name> and its exit names xrti1_<name>_exits
 * (the last is the hit; they key the rows of spec/cycles.csv); both are declared here from the
 * table (XRTI1_VARIANTS, generated into build/gen/xrti_variants.h), and xrti1.c dispatches to them.
 * A test reads the RTI_WORDS input words and fills *r from a result with t, b1, b2 at canonical NaN. */
#ifndef RTI_TRIANGLE_H
#define RTI_TRIANGLE_H

#include "rti_core.h"
#include "xrti_variants.h"

typedef struct {
    const char *const *names;
    unsigned count;
} rti_exit_list;

#define XRTI1_DECLARE_TEST(name, constant, rtl_encodings)                                            \
    void xrti1_##name(const uint32_t in[RTI_WORDS], rti_result *r);                                  \
    extern const rti_exit_list xrti1_##name##_exits;
XRTI1_VARIANTS(XRTI1_DECLARE_TEST)
#undef XRTI1_DECLARE_TEST

#endif
