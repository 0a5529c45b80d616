/* Batch co-verification: one Spike launch runs every input vector through the extension.
 *   batch.elf IN OUT    IN: n x 15 little-endian fp32 words; OUT: n x {ret, t, b1, b2}
 * Built twice: with the spec's encodings, and (RTI_RTL_ENCODINGS) with the RTL's, which have
 * no readback (t, b1, b2 are then written as the canonical NaN; the plugin's trace has them). */
#include <stdint.h>
#include <stdio.h>

#include "rti.h"
#include "xrti_runtime.h"

#define CHUNK 1024

static rti_block inputs[CHUNK];
static uint32_t outputs[CHUNK][4];

#ifdef RTI_RTL_ENCODINGS
static void intersect(const void *input, void *out)
{
    uint32_t *output = out;
    rti_rtl_load(input);
    output[0] = rti_test();
    output[1] = output[2] = output[3] = 0x7FC00000u; /* the RTL has no readback */
}
#else
static uint32_t bits(float f)
{
    union { float f; uint32_t u; } v = {f};
    return v.u;
}

static void intersect(const void *input, void *out)
{
    uint32_t *output = out;
    rti_load(input);
    output[0] = rti_test();
    output[1] = bits(rti_get_t());
    output[2] = bits(rti_get_b1());
    output[3] = bits(rti_get_b2());
}
#endif

int main(int argc, char **argv)
{
    if (argc != 3) {
        printf("usage: batch.elf IN OUT\n");
        return 2;
    }
    int in = xrti_host_open(argv[1]), out = xrti_host_create(argv[2]);
    if (in < 0 || out < 0) {
        printf("batch: cannot open %s\n", in < 0 ? argv[1] : argv[2]);
        return 2;
    }
    long total = xrti_host_each_record(in, out, inputs, sizeof inputs[0], outputs, sizeof outputs[0], CHUNK, intersect);
    if (total == XRTI_HOST_PARTIAL_RECORD) {
        printf("batch: %s is not a whole number of 60-byte vectors\n", argv[1]);
        return 2;
    }
    if (total < 0)
        return 3;
    xrti_host_close(in);
    xrti_host_close(out);
    printf("batch: %ld vectors\n", total);
    return 0;
}
