/* The trace family's traps: misaligned node and triangle arrays, and a node or triangle the walk
 * reaches past the end of RAM after it has recorded a closer hit on its copy of the state. Each must
 * trap with the state (compared through rtsave) and rd unchanged. Run with
 * spike -m0x80000000:0x10000000, so RAM ends at 0x90000000. Reserved encodings are appended by the
 * test as XRTITRACE_RESERVED_WORDS (from spec/xrti.toml). */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "rtitrace.h"
#include "trap_report.h"

#define RAM_END 0x90000000u
#define SENTINEL 0x5a5a5a5aul

/* A ray down the z axis at (0.25, 0.25) from z = 3: child 0 (entered at t = 1.8) is a leaf holding
 * triangle 0, hit at t = 2; child 1 (entered at t = 1.95, before that hit) is scene-dependent. */
static const rti2_ray ray = {{0.25f, 0.25f, 3.0f}, {0.0f, 0.0f, -1.0f}, 100.0f};
static const rti_triangle triangles[2] = {{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {{0, 0, -1}, {1, 0, -1}, {0, 1, -1}}};
#define BOX0 {{0, 0, 0.9f}, {1, 1, 1.2f}}
#define BOX1 {{0, 0, -1.1f}, {1, 1, 1.05f}}
static rti2_node nodes[2] = {{{BOX0, BOX1}, {0, 1}, {1, 0}},           /* child 1: inner node 1 */
                             {{BOX1, {{1, 1, 1}, {-1, -1, -1}}}, {1, 0}, {1, 0}}}; /* triangle 1; empty slot */
/* The same root as a quantized node (spec/xrtitrace.md "Quantized nodes"), by hand: origin (0, 0, -2),
 * every exponent byte 121 (steps of 2^-6); child 0 z planes bytes 185 and 205 (0.890625, 1.203125:
 * entered at t = 1.796875), child 1 z planes 57 and 196 (-1.109375, 1.0625: entered at 1.9375, before
 * the hit at t = 2); x and y bytes 0 and 64 (0 and 1). Child 0: the leaf of triangle 0; child 1 an
 * empty slot (count 31), then an inner node the test places. */
#define QNODE_CHILD(ref, count) ((uint32_t)(ref) | (uint32_t)(count) << 27)
static rtitrace_qnode qnodes[1] = {{{0x00000000u, 0x00000000u, 0xC0000000u, 0x00797979u, 0x40B90000u, 0x0000CD40u,
                                     0xC4404039u, QNODE_CHILD(0, 1), QNODE_CHILD(0, 31)}}};
static rti2_state_block good, now;

static unsigned long trace(const rti2_node *n, const rti_triangle *t)
{
    unsigned long rd = SENTINEL;
    __asm__ volatile(".insn r 0x7B, 7, 0, %0, %1, %2" : "+r"(rd) : "r"(n), "r"(t) : "memory");
    return rd;
}

static unsigned long traceq(const rtitrace_qnode *n, const rti_triangle *t)
{
    unsigned long rd = SENTINEL;
    __asm__ volatile(".insn r 0x7B, 7, 2, %0, %1, %2" : "+r"(rd) : "r"(n), "r"(t) : "memory");
    return rd;
}

/* A walk that completed: its trap report, rd and the hit it recorded. */
static void report_hit(const char *what, unsigned long rd)
{
    report(what);
    float t = rti2_get_t_max();
    uint32_t t_bits;
    memcpy(&t_bits, &t, sizeof t_bits);
    printf("%s rd %lu t_max %08lx primitive %lu\n", what, rd, (unsigned long)t_bits, (unsigned long)rti2_get_primitive());
}

static void expect_unchanged(const char *what, unsigned long rd)
{
    rti2_save(&now);
    report(what);
    printf("%s state %s rd %s\n", what, memcmp(&now, &good, sizeof now) ? "changed" : "unchanged",
           rd == SENTINEL ? "unchanged" : "written");
}

static void start(void)
{
    rti2_load_ray(&ray);
    rti2_save(&good);
}

int main(void)
{
    start();
    unsigned long rd = trace(nodes, triangles);
    report_hit("trace", rd);

    start();
    rd = trace((const rti2_node *)((uintptr_t)nodes + 4), triangles);
    expect_unchanged("misaligned nodes", rd);
    printf("misaligned nodes at %#lx\n", (unsigned long)(uintptr_t)nodes + 4);

    start();
    rd = trace(nodes, (const rti_triangle *)((uintptr_t)triangles + 2));
    expect_unchanged("misaligned triangles", rd);
    printf("misaligned triangles at %#lx\n", (unsigned long)(uintptr_t)triangles + 2);

    /* child 1 of the root: an inner node whose index puts it at the end of RAM */
    uint32_t past = (RAM_END - (uint32_t)(uintptr_t)nodes) / 64;
    nodes[0].ref[1] = past;
    start();
    rd = trace(nodes, triangles);
    expect_unchanged("unmapped node", rd);
    printf("unmapped node at %#lx\n", (unsigned long)((uintptr_t)nodes + 64ul * past));

    /* child 1 of the root: a leaf whose triangle lies past the end of RAM */
    past = (RAM_END - (uint32_t)(uintptr_t)triangles) / 36 + 1;
    nodes[0].ref[1] = past;
    nodes[0].count[1] = 1;
    start();
    rd = trace(nodes, triangles);
    expect_unchanged("unmapped triangle", rd);
    printf("unmapped triangle at %#lx\n", (unsigned long)((uintptr_t)triangles + 36ul * past));

    /* rttraceq.s: the hit in child 0; 4-byte aligned nodes; child 1 an inner node past the end of RAM */
    start();
    rd = traceq(qnodes, triangles);
    report_hit("traceq", rd);

    start();
    rd = traceq((const rtitrace_qnode *)((uintptr_t)qnodes + 2), triangles);
    expect_unchanged("misaligned qnodes", rd);
    printf("misaligned qnodes at %#lx\n", (unsigned long)(uintptr_t)qnodes + 2);

    past = (RAM_END - (uint32_t)(uintptr_t)qnodes) / 36 + 1;
    qnodes[0].word[8] = QNODE_CHILD(past, 0);
    start();
    rd = traceq(qnodes, triangles);
    expect_unchanged("unmapped qnode", rd);
    printf("unmapped qnode at %#lx\n", (unsigned long)((uintptr_t)qnodes + 36ul * past));

    XRTITRACE_RESERVED_WORDS
    return 0;
}
