/* The two-hart check of Xrti 2's per-hart ray state (xrti2_harts.c, xrtitrace_harts.c): under
 * spike -p2 both harts run the program's trace_own_ray(hart) ROUNDS times at once (load the hart's
 * own ray, run the instruction, return whether it reported a hit), and each checks that it always
 * reads back its own closest hit, the first round's. main prints each hart's outcome. */
#ifndef RAY_HARTS_H
#define RAY_HARTS_H

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "rti2.h"
#include "xrti_runtime.h"

#define ROUNDS 2000

static int trace_own_ray(int hart);

struct outcome {
    uint32_t primitive, t_max, mismatches;
};
static volatile struct outcome outcomes[2];
static volatile int hart1_done;

static void exercise(int hart)
{
    struct outcome o = {0, 0, 0};
    for (int round = 0; round < ROUNDS; round++) {
        int hit = trace_own_ray(hart);
        float t = rti2_get_t_max();
        uint32_t t_bits, primitive = rti2_get_primitive();
        memcpy(&t_bits, &t, sizeof t_bits);
        if (round == 0)
            o.primitive = primitive, o.t_max = t_bits;
        o.mismatches += !hit || primitive != o.primitive || t_bits != o.t_max;
    }
    outcomes[hart].primitive = o.primitive, outcomes[hart].t_max = o.t_max, outcomes[hart].mismatches = o.mismatches;
}

void xrti_secondary_main(unsigned long hartid)
{
    if (hartid != 1)
        return;
    exercise(1);
    __asm__ volatile("fence" ::: "memory");
    hart1_done = 1;
}

int main(void)
{
    exercise(0);
    while (!hart1_done)
        ;
    __asm__ volatile("fence" ::: "memory");
    for (int h = 0; h < 2; h++)
        printf("hart %d primitive %08lx t_max %08lx mismatches %lu\n", h, (unsigned long)outcomes[h].primitive,
               (unsigned long)outcomes[h].t_max, (unsigned long)outcomes[h].mismatches);
    return 0;
}

#endif
