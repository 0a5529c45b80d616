/* rtiwt (xrti1_rtiwt): the watertight test (watertight.h) on Xrti 1.0's 15 input words. */
#include "exit_path.h"
#include "triangle.h"
#include "watertight.h"

enum { WT_DEGENERATE, WT_EDGE, WT_DET, WT_T, WT_T_BOUND, WT_HIT, WT_EXITS };
static const char *const exit_names[WT_EXITS] = {"DEGENERATE", "EDGE", "DET", "T", "T_BOUND", "HIT"};
const rti_exit_list xrti1_rtiwt_exits = {exit_names, WT_EXITS};

void xrti1_rtiwt(const uint32_t in[RTI_WORDS], rti_result *r)
{
    if (!wt_all_finite(in, RTI_WORDS))
        return finish(r, WT_DEGENERATE, WT_HIT);
    vec3 p0 = load_vec(in + RTI_P0), p1 = load_vec(in + RTI_P1), p2 = load_vec(in + RTI_P2);
    vec3 o = load_vec(in + RTI_ORIGIN), d = load_vec(in + RTI_DIR);
    if (wt_degenerate(p0, p1, p2))
        return finish(r, WT_DEGENERATE, WT_HIT);

    wt_ray ray = wt_ray_setup(d, r); /* per ray, not per triangle: here once per rti.s */
    static const unsigned exit_of[] = {[WT_MISS_EDGE] = WT_EDGE, [WT_MISS_PLANE] = WT_DET, [WT_MISS_BEHIND] = WT_T};
    wt_point q[3];
    float e[3], det, t_scaled;
    wt_outcome outcome = wt_distance(&ray, o, p0, p1, p2, q, e, &det, &t_scaled, &r->flags);
    if (outcome != WT_AHEAD)
        return finish(r, exit_of[outcome], WT_HIT);

    float inv_det = f_div(1.0f, det);
    division_wave(r, special(det), 1, 0);
    float t = f_mul(t_scaled, inv_det);
    r->t = to_bits(t);
    r->b1 = to_bits(f_mul(e[1], inv_det));
    r->b2 = to_bits(f_mul(e[2], inv_det));
    if (wt_t_too_close(q, e, t, inv_det) || isinf(t))
        return finish(r, WT_T_BOUND, WT_HIT);
    finish(r, WT_HIT, WT_HIT);
}
