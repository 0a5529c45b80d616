/* Per-hart Xrti 2 state: each hart loads its own ray and hits its own triangle (ray_harts.h). */
#include "ray_harts.h"

/* Hart 0 hits its triangle at t = 2 (primitive 0x10), hart 1 at t = 3 (primitive 0x21). */
static const rti2_ray rays[2] = {{{0.25f, 0.25f, 3.0f}, {0, 0, -1}, 100.0f}, {{0.25f, 0.25f, -2.0f}, {0, 0, 1}, 100.0f}};
static const rti_triangle triangles[2] = {{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {{0, 0, 1}, {0, 1, 1}, {1, 0, 1}}};
static const uint32_t primitives[2] = {0x10, 0x21};

static int trace_own_ray(int hart)
{
    rti2_load_ray(&rays[hart]);
    return rti2_closest_hit(&triangles[hart], primitives[hart]);
}
