/* The trace family's co-verification: every ray of RAYS through one scene in one Spike launch.
 *   xrtitrace_batch.elf trace|occ|traceq|occq SCENE RAYS OUT
 *   SCENE: the node count, the triangle count, the nodes (BVH2, 16 words each; quantized for traceq and
 *   occq, 9 words each), the triangles (9 words each)
 *   RAYS: 7 words each (origin, direction, t_max)
 *   OUT: per ray, x[rd] of rttrace.s (trace), rtocc.s (occ), rttraceq.s or rtoccq.s after its own rtray.s, then the 16-word
 *   state block rtsave writes. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "rtitrace.h"
#include "xrti_runtime.h"

enum { MAX_NODES = 8192, MAX_TRIANGLES = 16384, CHUNK = 256 };

static union {
    rti2_node bvh2[MAX_NODES]; /* 64-byte aligned */
    rtitrace_qnode quantized[MAX_NODES];
} nodes;
static int any_hit, quantized;
static rti_triangle triangles[MAX_TRIANGLES];
static rti2_ray rays[CHUNK];
static uint32_t outputs[CHUNK][17];
static rti2_state_block block;

static int load_scene(const char *path)
{
    uint32_t counts[2];
    int in = xrti_host_open(path);
    if (in < 0 || xrti_host_read_all(in, counts, sizeof counts) != (long)sizeof counts || counts[0] > MAX_NODES ||
        counts[1] > MAX_TRIANGLES)
        return -1;
    long node_bytes = (long)counts[0] * (long)(quantized ? sizeof nodes.quantized[0] : sizeof nodes.bvh2[0]),
         triangle_bytes = (long)counts[1] * (long)sizeof triangles[0];
    if (xrti_host_read_all(in, &nodes, node_bytes) != node_bytes ||
        xrti_host_read_all(in, triangles, triangle_bytes) != triangle_bytes)
        return -1;
    return xrti_host_close(in);
}

/* One ray: x[rd] of its walk, then the state block rtsave writes after it. */
static void walk(const void *ray, void *out)
{
    uint32_t *output = out;
    rti2_load_ray(ray);
    if (quantized)
        output[0] = any_hit ? rtitrace_any_hit_q(nodes.quantized, triangles) : rtitrace_closest_hit_q(nodes.quantized, triangles);
    else
        output[0] = any_hit ? rtitrace_any_hit(nodes.bvh2, triangles) : rtitrace_closest_hit(nodes.bvh2, triangles);
    rti2_save(&block);
    memcpy(&output[1], block.word, sizeof block.word);
}

int main(int argc, char **argv)
{
    if (argc != 5 || (strcmp(argv[1], "trace") && strcmp(argv[1], "occ") && strcmp(argv[1], "traceq") &&
                      strcmp(argv[1], "occq"))) {
        printf("usage: xrtitrace_batch.elf trace|occ|traceq|occq SCENE RAYS OUT\n");
        return 2;
    }
    any_hit = argv[1][0] == 'o';
    quantized = argv[1][strlen(argv[1]) - 1] == 'q';
    if (load_scene(argv[2]) < 0) {
        printf("xrtitrace_batch: %s is not a scene of at most %d nodes and %d triangles\n", argv[2], MAX_NODES,
               MAX_TRIANGLES);
        return 2;
    }
    int in = xrti_host_open(argv[3]), out = xrti_host_create(argv[4]);
    if (in < 0 || out < 0) {
        printf("xrtitrace_batch: cannot open %s\n", in < 0 ? argv[3] : argv[4]);
        return 2;
    }
    long total = xrti_host_each_record(in, out, rays, sizeof rays[0], outputs, sizeof outputs[0], CHUNK, walk);
    if (total == XRTI_HOST_PARTIAL_RECORD) {
        printf("xrtitrace_batch: %s is not a whole number of 28-byte rays\n", argv[3]);
        return 2;
    }
    if (total < 0)
        return 3;
    xrti_host_close(in);
    xrti_host_close(out);
    printf("xrtitrace_batch: %ld rays\n", total);
    return 0;
}
