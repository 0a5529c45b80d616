/* rtitrace.h: C intrinsics for the trace family (ISA token xrtitrace, spec/xrtitrace.md): the BVH2
 * walk in the unit, on Xrti 2's ray state (rti2.h: load the ray with rti2_load_ray, read the hit
 * record back with rti2_get_*).
 *
 * On RISC-V each function is one instruction, emitted with `.insn` so that stock GCC 12 and
 * clang 19 assemble it; define XRTI_ASM_MNEMONICS for an assembler that knows the family.
 * Elsewhere the functions run the numeric core (core/xrtitrace.c on rti2.h's per-thread ray state),
 * bit-identical to the Spike plugin. Encodings: spec/xrti.toml (tests check this header against it).
 */
#ifndef RTITRACE_H
#define RTITRACE_H

#include <stdint.h>

#include "rti2.h" /* rti2_node: the 64-byte BVH2 node; rti_triangle: the 9-word triangle */

/* Result bits of rtitrace_closest_hit() and rtitrace_any_hit(). INCOMPLETE: the unit's stack
 * overflowed (or its step limit was reached); the record holds the closest hit of the triangles it
 * tested, and the program finishes the ray with rtnode.s from the root. */
enum { RTITRACE_HIT = 1, RTITRACE_INCOMPLETE = 2 };
enum { RTITRACE_STACK = 16 }; /* the unit's stack entries */

/* The quantized node of rttraceq.s / rtoccq.s (spec/xrtitrace.md "Quantized nodes"): 9 words, 4-byte
 * aligned, node i at nodes + i. Built by xrti/render/scene.py. */
typedef struct {
    uint32_t word[9];
} rtitrace_qnode;

/* Statistics CSRs (only with --isa=..._xrtitrace): read them with rti_read_csr() of rti.h. */
#define RTITRACE_CSR_RTTRACECNT 0xCC8    /* rttrace.s and rtocc.s executed */
#define RTITRACE_CSR_RTTRACECYCLES 0xCC9 /* their annotated accelerator cycles */
#define RTITRACE_CSR_RTTRACENODES 0xCCA  /* nodes the walks tested */
#define RTITRACE_CSR_RTTRACETRIS 0xCCB   /* triangles the walks tested */

#if defined(__riscv)

#ifdef XRTI_ASM_MNEMONICS
#define RTITRACE_ASM_TRACE "rttrace.s %0, (%1), %2"
#define RTITRACE_ASM_OCC "rtocc.s %0, (%1), %2"
#define RTITRACE_ASM_TRACEQ "rttraceq.s %0, (%1), %2"
#define RTITRACE_ASM_OCCQ "rtoccq.s %0, (%1), %2"
#else
#define RTITRACE_ASM_TRACE ".insn r 0x7B, 7, 0, %0, %1, %2"
#define RTITRACE_ASM_OCC ".insn r 0x7B, 7, 1, %0, %1, %2"
#define RTITRACE_ASM_TRACEQ ".insn r 0x7B, 7, 2, %0, %1, %2"
#define RTITRACE_ASM_OCCQ ".insn r 0x7B, 7, 3, %0, %1, %2"
#endif

/* The unit reads any node and triangle of the scene: the "memory" clobber says so. */
static inline unsigned rtitrace_closest_hit(const rti2_node *nodes, const rti_triangle *triangles)
{
    unsigned long result;
    __asm__ volatile(RTITRACE_ASM_TRACE : "=r"(result) : "r"(nodes), "r"(triangles) : "memory");
    return (unsigned)result;
}

static inline unsigned rtitrace_any_hit(const rti2_node *nodes, const rti_triangle *triangles)
{
    unsigned long result;
    __asm__ volatile(RTITRACE_ASM_OCC : "=r"(result) : "r"(nodes), "r"(triangles) : "memory");
    return (unsigned)result;
}

static inline unsigned rtitrace_closest_hit_q(const rtitrace_qnode *nodes, const rti_triangle *triangles)
{
    unsigned long result;
    __asm__ volatile(RTITRACE_ASM_TRACEQ : "=r"(result) : "r"(nodes), "r"(triangles) : "memory");
    return (unsigned)result;
}

static inline unsigned rtitrace_any_hit_q(const rtitrace_qnode *nodes, const rti_triangle *triangles)
{
    unsigned long result;
    __asm__ volatile(RTITRACE_ASM_OCCQ : "=r"(result) : "r"(nodes), "r"(triangles) : "memory");
    return (unsigned)result;
}

#else /* host fallback */

#include "xrtitrace.h"

static inline unsigned rtitrace_host(const rti2_node *nodes, const rti_triangle *triangles, int any_hit)
{
    uint32_t result;
    xrtitrace_walk(rti2_host(), (uint64_t)(uintptr_t)nodes, (uint64_t)(uintptr_t)triangles, any_hit, xrtitrace_read_host,
                   0, 0, 0, &result);
    return result;
}
static inline unsigned rtitrace_host_q(const rtitrace_qnode *nodes, const rti_triangle *triangles, int any_hit)
{
    uint32_t result;
    xrtitrace_walk_qnode(rti2_host(), (uint64_t)(uintptr_t)nodes, (uint64_t)(uintptr_t)triangles, any_hit,
                         xrtitrace_read_host, 0, 0, 0, &result);
    return result;
}
static inline unsigned rtitrace_closest_hit(const rti2_node *nodes, const rti_triangle *triangles)
{
    return rtitrace_host(nodes, triangles, 0);
}
static inline unsigned rtitrace_any_hit(const rti2_node *nodes, const rti_triangle *triangles)
{
    return rtitrace_host(nodes, triangles, 1);
}
static inline unsigned rtitrace_closest_hit_q(const rtitrace_qnode *nodes, const rti_triangle *triangles)
{
    return rtitrace_host_q(nodes, triangles, 0);
}
static inline unsigned rtitrace_any_hit_q(const rtitrace_qnode *nodes, const rti_triangle *triangles)
{
    return rtitrace_host_q(nodes, triangles, 1);
}

#endif

#endif
