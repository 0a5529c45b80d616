/* rtimt (xrti1_rtimt): Moller-Trumbore (JGT 1997), no epsilon, the paper's strict inequalities. */
#include "exit_path.h"
#include "triangle.h"
#include "vec3.h"

/* Each bound is its own exit, as the RTL splits a sign test from a compare against 1. */
enum { MT_DET, MT_U_LOW, MT_U_HIGH, MT_V_LOW, MT_UV_HIGH, MT_T, MT_HIT, MT_EXITS };
static const char *const exit_names[MT_EXITS] = {"DET", "U_LOW", "U_HIGH", "V_LOW", "UV_HIGH", "T", "HIT"};
const rti_exit_list xrti1_rtimt_exits = {exit_names, MT_EXITS};

void xrti1_rtimt(const uint32_t in[RTI_WORDS], rti_result *r)
{
    vec3 p0 = load_vec(in + RTI_P0), p1 = load_vec(in + RTI_P1), p2 = load_vec(in + RTI_P2);
    vec3 o = load_vec(in + RTI_ORIGIN), d = load_vec(in + RTI_DIR);

    vec3 e1 = v_sub(p1, p0), e2 = v_sub(p2, p0);
    vec3 pvec = v_cross(d, e2);
    float det = v_dot(e1, pvec);
    if (!(det < 0.0f || det > 0.0f)) /* parallel ray, degenerate triangle, or NaN */
        return finish(r, MT_DET, MT_HIT);
    float inv_det = f_div(1.0f, det);
    division_wave(r, special(det), 1, 0);

    vec3 tvec = v_sub(o, p0);
    float u = f_mul(v_dot(tvec, pvec), inv_det);
    r->b1 = to_bits(u);
    if (!(u > 0.0f))
        return finish(r, MT_U_LOW, MT_HIT);
    if (!(u < 1.0f))
        return finish(r, MT_U_HIGH, MT_HIT);
    vec3 qvec = v_cross(tvec, e1);
    float v = f_mul(v_dot(d, qvec), inv_det);
    r->b2 = to_bits(v);
    if (!(v > 0.0f))
        return finish(r, MT_V_LOW, MT_HIT);
    if (!(f_add(u, v) < 1.0f))
        return finish(r, MT_UV_HIGH, MT_HIT);
    float t = f_mul(v_dot(e2, qvec), inv_det);
    r->t = to_bits(t);
    if (!(t > 0.0f))
        return finish(r, MT_T, MT_HIT);
    finish(r, MT_HIT, MT_HIT);
}
