/* Xrti 2 co-verification: one Spike launch runs every record through the extension.
 *   xrti2_batch.elf MODE IN OUT   MODE: node, tri (rttri.s) or any (rtany.s)
 *   IN: records of 24 words: the ray (7), the primitive id (1), then a node (16) or a triangle (9, padded)
 *   OUT: per record, x[rd] of the test, then the 16-word state block rtsave writes after it. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "rti2.h"
#include "xrti_runtime.h"

#define CHUNK 256

struct record {
    rti2_ray ray;
    uint32_t primitive;
    uint32_t payload[16];
};

static struct record inputs[CHUNK];
static uint32_t outputs[CHUNK][17];
static rti2_node node;
static rti2_state_block block;

static char mode;

static uint32_t run(const struct record *r)
{
    rti2_load_ray(&r->ray);
    if (mode == 'n') {
        memcpy(&node, r->payload, sizeof node); /* rtnode.s wants the node 64-byte aligned */
        return rti2_node_test(&node);
    }
    const rti_triangle *triangle = (const rti_triangle *)r->payload;
    return mode == 't' ? rti2_closest_hit(triangle, r->primitive) : rti2_any_hit(triangle, r->primitive);
}

/* One record: x[rd], then the state block rtsave writes after the test. */
static void test(const void *input, void *out)
{
    uint32_t *output = out;
    output[0] = run(input);
    rti2_save(&block);
    memcpy(&output[1], block.word, sizeof block.word);
}

int main(int argc, char **argv)
{
    if (argc != 4 || (strcmp(argv[1], "node") && strcmp(argv[1], "tri") && strcmp(argv[1], "any"))) {
        printf("usage: xrti2_batch.elf node|tri|any IN OUT\n");
        return 2;
    }
    mode = argv[1][0];
    int in = xrti_host_open(argv[2]), out = xrti_host_create(argv[3]);
    if (in < 0 || out < 0) {
        printf("xrti2_batch: cannot open %s\n", in < 0 ? argv[2] : argv[3]);
        return 2;
    }
    long total = xrti_host_each_record(in, out, inputs, sizeof inputs[0], outputs, sizeof outputs[0], CHUNK, test);
    if (total == XRTI_HOST_PARTIAL_RECORD) {
        printf("xrti2_batch: %s is not a whole number of 96-byte records\n", argv[2]);
        return 2;
    }
    if (total < 0)
        return 3;
    xrti_host_close(in);
    xrti_host_close(out);
    printf("xrti2_batch: %ld records\n", total);
    return 0;
}
