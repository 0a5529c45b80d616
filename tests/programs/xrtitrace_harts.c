/* Per-hart walks: under spike -p2 each hart loads its own ray and walks the same tree over and over
 * while the other does the same, and checks it always reads back its own closest hit. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "rtitrace.h"
#include "xrti_runtime.h"

#define ROUNDS 2000

/* Hart 0 comes down the z axis and hits triangle 0 (z = 1) at t = 2; hart 1 comes up it and hits
 * triangle 1 (z = -1) at t = 3, through the root's other child. */
static const rti2_ray rays[2] = {{{0.25f, 0.25f, 3.0f}, {0, 0, -1}, 100.0f}, {{0.25f, 0.25f, -4.0f}, {0, 0, 1}, 100.0f}};
static const rti_triangle triangles[2] = {{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {{0, 0, -1}, {1, 0, -1}, {0, 1, -1}}};
static const rti2_node nodes[2] = {{{{{0, 0, 0.9f}, {1, 1, 1.2f}}, {{0, 0, -1.1f}, {1, 1, 0}}}, {0, 1}, {1, 0}},
                                   {{{{0, 0, -1.1f}, {1, 1, -0.9f}}, {{1, 1, 1}, {-1, -1, -1}}}, {1, 0}, {1, 0}}};

struct outcome {
    uint32_t primitive, t_max, mismatches;
};
static volatile struct outcome outcomes[2];
static volatile int hart1_done;

static struct outcome exercise(int hart)
{
    struct outcome o = {0, 0, 0};
    for (int round = 0; round < ROUNDS; round++) {
        rti2_load_ray(&rays[hart]);
        unsigned result = rtitrace_closest_hit(nodes, triangles);
        float t = rti2_get_t_max();
        uint32_t t_bits, primitive = rti2_get_primitive();
        memcpy(&t_bits, &t, sizeof t_bits);
        if (round == 0)
            o.primitive = primitive, o.t_max = t_bits;
        o.mismatches += result != RTITRACE_HIT || primitive != o.primitive || t_bits != o.t_max;
    }
    return o;
}

void xrti_secondary_main(unsigned long hartid)
{
    if (hartid != 1)
        return;
    struct outcome o = exercise(1);
    outcomes[1].primitive = o.primitive, outcomes[1].t_max = o.t_max, outcomes[1].mismatches = o.mismatches;
    __asm__ volatile("fence" ::: "memory");
    hart1_done = 1;
}

int main(void)
{
    struct outcome o = exercise(0);
    outcomes[0].primitive = o.primitive, outcomes[0].t_max = o.t_max, outcomes[0].mismatches = o.mismatches;
    while (!hart1_done)
        ;
    __asm__ volatile("fence" ::: "memory");
    for (int h = 0; h < 2; h++)
        printf("hart %d primitive %08lx t_max %08lx mismatches %lu\n", h, (unsigned long)outcomes[h].primitive,
               (unsigned long)outcomes[h].t_max, (unsigned long)outcomes[h].mismatches);
    return 0;
}
