/* rti and rtirtl: plane, hit point, barycentrics, in the RTL's dataflow (docs/rtl.md section 0.3,
 * "Dataflow, bit-exact"). One function for both: they differ only in the divider and the checks. */
#include "exit_path.h"
#include "triangle.h"
#include "vec3.h"

enum { PR_DIV_T, PR_BARY_DOTS1, PR_BARY_DOTS1_CMP, PR_BARY_DOTS2, PR_BARY_DOTS2_CMP, PR_BARY_FIN,
       PR_BARY_FIN_CMP, PR_INT, PR_EXITS };
static const char *const exit_names[PR_EXITS] = {
    "DIV_T", "BARY_DOTS1", "BARY_DOTS1_CMP", "BARY_DOTS2", "BARY_DOTS2_CMP", "BARY_FIN", "BARY_FIN_CMP", "INT"};
const rti_exit_list xrti1_rti_exits = {exit_names, PR_EXITS}, xrti1_rtirtl_exits = {exit_names, PR_EXITS};

/* The RTL's divider (docs/rtl.md section 4.2): the quotient truncated to 26 fraction bits, then
 * rounded to nearest-even without a sticky bit from the remainder. */
static float rtl_div(float a, float b)
{
    if (special(a) || special(b))
        return f_div(a, b); /* the special-case bypass gives IEEE results */
    int ea, eb;
    float fa = frexpf(fabsf(a), &ea), fb = frexpf(fabsf(b), &eb); /* significands in [0.5, 1) */
    uint64_t ma = (uint64_t)ldexpf(fa, 24), mb = (uint64_t)ldexpf(fb, 24);
    uint64_t q = (ma << 26) / mb; /* floor(ma/mb * 2^26): 26 fraction bits, remainder dropped */
    double truncated = ldexp((double)q, ea - eb - 26); /* exact: q < 2^27 */
    OPAQUE(truncated);
    float r = (float)truncated; /* the one RNE rounding, with no sticky bit from the remainder */
    return signbit(a) != signbit(b) ? -r : r;
}

uint32_t rti_rtl_divide(uint32_t a, uint32_t b) { return to_bits(rtl_div(from_bits(a), from_bits(b))); }

/* The "sign" checks: intended, 0 < v (NaN fails); as built, bit 0 must be clear and v != +0. */
static int positive(float v, int as_built)
{
    return as_built ? (to_bits(v) & 1u) == 0 && to_bits(v) != 0 : v > 0.0f;
}

static void plane_ray(const uint32_t in[RTI_WORDS], int as_built, rti_result *r)
{
    float (*divide)(float, float) = as_built ? rtl_div : f_div;
    vec3 p0 = load_vec(in + RTI_P0), p1 = load_vec(in + RTI_P1), p2 = load_vec(in + RTI_P2);
    vec3 o = load_vec(in + RTI_ORIGIN), d = load_vec(in + RTI_DIR);

    vec3 ac = v_sub(p2, p0), ab = v_sub(p1, p0), pr = v_sub(p0, o);
    vec3 n = v_cross(ab, ac);
    float num = v_dot(pr, n), den = v_dot(d, n);
    float t = divide(num, den);
    division_wave(r, special(num) || special(den), 1, 0);
    r->t = to_bits(t);
    if (!positive(t, as_built))
        return finish(r, PR_DIV_T, PR_INT);

    vec3 p = {f_fma(t, d.x, o.x), f_fma(t, d.y, o.y), f_fma(t, d.z, o.z)};
    vec3 a1 = v_cross(ac, n), a2 = v_cross(ab, n);
    float d1 = v_dot(a1, ab);
    vec3 e1 = {divide(a1.x, d1), divide(a1.y, d1), divide(a1.z, d1)};
    division_wave(r, special(d1) ? 3 : special(a1.x) + special(a1.y) + special(a1.z), 3, as_built);
    float d2 = v_dot(a2, ac);
    vec3 e2 = {divide(a2.x, d2), divide(a2.y, d2), divide(a2.z, d2)};
    division_wave(r, special(d2) ? 3 : special(a2.x) + special(a2.y) + special(a2.z), 3, as_built);
    vec3 pp = v_sub(p, p0);

    float b1 = v_dot(e1, pp);
    r->b1 = to_bits(b1);
    if (!positive(b1, as_built))
        return finish(r, PR_BARY_DOTS1, PR_INT);
    if (!(b1 < 1.0f))
        return finish(r, PR_BARY_DOTS1_CMP, PR_INT);

    float b2 = v_dot(e2, pp);
    r->b2 = to_bits(b2);
    if (!positive(b2, as_built))
        return finish(r, PR_BARY_DOTS2, PR_INT);
    if (!(b2 < 1.0f))
        return finish(r, PR_BARY_DOTS2_CMP, PR_INT);

    float b0 = f_sub(1.0f, b1), s = f_sub(b0, b2); /* s = 1 - b1 - b2, the weight of p0 */
    if (!positive(s, as_built))
        return finish(r, PR_BARY_FIN, PR_INT);
    /* As built, the last compare takes the latched 1 - b1 instead of s. */
    if (!((as_built ? b0 : s) < 1.0f))
        return finish(r, PR_BARY_FIN_CMP, PR_INT);
    finish(r, PR_INT, PR_INT);
}

void xrti1_rti(const uint32_t in[RTI_WORDS], rti_result *r) { plane_ray(in, 0, r); }
void xrti1_rtirtl(const uint32_t in[RTI_WORDS], rti_result *r) { plane_ray(in, 1, r); }
