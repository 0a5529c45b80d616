/* Per-hart walks: each hart loads its own ray and walks the same tree with rttrace.s (ray_harts.h). */
#include "rtitrace.h"
#include "ray_harts.h"

/* Hart 0 comes down the z axis and hits triangle 0 (z = 1) at t = 2; hart 1 comes up it and hits
 * triangle 1 (z = -1) at t = 3, through the root's other child. */
static const rti2_ray rays[2] = {{{0.25f, 0.25f, 3.0f}, {0, 0, -1}, 100.0f}, {{0.25f, 0.25f, -4.0f}, {0, 0, 1}, 100.0f}};
static const rti_triangle triangles[2] = {{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {{0, 0, -1}, {1, 0, -1}, {0, 1, -1}}};
static const rti2_node nodes[2] = {{{{{0, 0, 0.9f}, {1, 1, 1.2f}}, {{0, 0, -1.1f}, {1, 1, 0}}}, {0, 1}, {1, 0}},
                                   {{{{0, 0, -1.1f}, {1, 1, -0.9f}}, {{1, 1, 1}, {-1, -1, -1}}}, {1, 0}, {1, 0}}};

static int trace_own_ray(int hart)
{
    rti2_load_ray(&rays[hart]);
    return rtitrace_closest_hit(nodes, triangles) == RTITRACE_HIT;  /* a hit, and complete */
}
