/* The ray tracer's leaf test: the one function that differs between the builds (leaf_test.c). */
#ifndef LEAF_TEST_H
#define LEAF_TEST_H

#include "rti.h"

typedef struct {
    rti_block block; /* the ray sits in Xrti 1.0's input order; each of its tests copies a triangle in */
    float t_max;     /* after block.ray: Xrti 2's rtray.s reads origin, direction, t_max in place (traversal.h) */
} traced_ray;

/* Returns 1 if the ray hits the triangle; then, if want_hit, *hit holds t, b1, b2. Shadow rays
 * pass want_hit = 0: they need the hit flag alone. */
int leaf_test(traced_ray *ray, const rti_triangle *triangle, rti_hit *hit, int want_hit);

#endif
