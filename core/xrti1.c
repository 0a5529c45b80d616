/* xrti1: Xrti 1.0's dispatcher (rti_core.h): one entry per variant of spec/variants.toml, each the
 * triangle test triangle.h declares for it. */
#include "fp.h"
#include "triangle.h"

static const struct {
    const char *name;
    void (*test)(const uint32_t in[RTI_WORDS], rti_result *r);
    const rti_exit_list *exits;
} variants[RTI_VARIANT_COUNT] = {
#define XRTI1_ENTRY(name, constant, rtl_encodings) [constant] = {#name, xrti1_##name, &xrti1_##name##_exits},
    XRTI1_VARIANTS(XRTI1_ENTRY)
#undef XRTI1_ENTRY
};

void rti_core_intersect(rti_variant variant, const uint32_t in[RTI_WORDS], rti_result *out)
{
    *out = (rti_result){.t = CANONICAL_NAN_BITS, .b1 = CANONICAL_NAN_BITS, .b2 = CANONICAL_NAN_BITS};
    if ((unsigned)variant < RTI_VARIANT_COUNT)
        variants[variant].test(in, out);
}

void rti_core_intersect_batch(rti_variant variant, unsigned long n, const uint32_t (*in)[RTI_WORDS], rti_result *out)
{
    for (unsigned long i = 0; i < n; i++)
        rti_core_intersect(variant, in[i], &out[i]);
}

const char *rti_variant_name(rti_variant variant)
{
    return (unsigned)variant < RTI_VARIANT_COUNT ? variants[variant].name : 0;
}

unsigned rti_exit_count(rti_variant variant)
{
    return (unsigned)variant < RTI_VARIANT_COUNT ? variants[variant].exits->count : 0;
}

const char *rti_exit_name(rti_variant variant, unsigned exit)
{
    return exit < rti_exit_count(variant) ? variants[variant].exits->names[exit] : 0;
}
