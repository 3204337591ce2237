/* Hill-type MTU (Geyer et al. 2003; GH2010). Equations as in model.md 3.3, Geyer sign
 * convention (v_CE < 0 = shortening). */
#include "muscle.h"

#include <math.h>

/* Denominator below which the force balance is considered degenerate [N]. */
#define RW_FV_DENOMINATOR_MIN 1e-9
/* Smallest CE length kept by the integrator, in l_opt (the buffer element normally keeps
 * l_CE above 1 - w; this only guards against a blow-up). */
#define RW_L_CE_MIN_NORM 1e-3
/* Constant of the eccentric branch of f_v (Geyer et al. 2003). */
#define RW_FV_ECCENTRIC_SLOPE 7.56

void rw_muscle_shape_prepare(RwMuscleShape *shape)
{
    shape->ln_c = log(shape->c);
    shape->inv_w = 1.0 / shape->w;
    shape->inv_half_w = 2.0 / shape->w;
    shape->inv_eps_ref = 1.0 / shape->eps_ref;
    {
        int exponent;
        const double mantissa = frexp(shape->N - 1.0, &exponent);
        /* the reciprocal of 2^(e-1) is exact if it is a normal number too */
        shape->inv_N_minus_1_exact = mantissa == 0.5 && exponent > -1020 && exponent < 1020
            ? 1.0 / (shape->N - 1.0) : 0.0;
    }
}

void rw_muscle_prepare(RwMuscleParams *p)
{
    p->inv_l_opt = 1.0 / p->l_opt;
    p->inv_l_slack = 1.0 / p->l_slack;
    p->v_scale = p->v_max * p->l_opt;
}

/* f_l = exp(ln(c) |(l - 1)/w|^3) */
double rw_muscle_force_length(const RwMuscleShape *shape, double l_ce_norm)
{
    const double x = fabs((l_ce_norm - 1.0) / shape->w);
    return exp(log(shape->c) * x * x * x);
}

/* Same law with the derived constants (hot loop of the sub-steps). */
static double rw_force_length_fast(const RwMuscleShape *shape, double l_ce_norm)
{
    const double x = fabs((l_ce_norm - 1.0) * shape->inv_w);
    return exp(shape->ln_c * x * x * x);
}

/* f_v: concentric (1 + v)/(1 - K v); eccentric N + (N - 1)(v - 1)/(7.56 K v + 1). */
double rw_muscle_force_velocity(const RwMuscleShape *shape, double v_norm)
{
    if (v_norm < 0.0) {
        return (1.0 + v_norm) / (1.0 - shape->K * v_norm);
    }
    return shape->N + (shape->N - 1.0) * (v_norm - 1.0) / (RW_FV_ECCENTRIC_SLOPE * shape->K * v_norm + 1.0);
}

/* Inverse of f_v for f_v in [0, N] (values outside are clamped, as libnmm does). */
double rw_muscle_velocity_from_fv(const RwMuscleShape *shape, double f_v)
{
    double t;
    if (f_v < 0.0) {
        f_v = 0.0;
    }
    if (f_v > shape->N) {
        f_v = shape->N;
    }
    if (f_v <= 1.0) {
        return (f_v - 1.0) / (1.0 + shape->K * f_v);
    }
    if (shape->inv_N_minus_1_exact != 0.0) { /* bitwise the same as the division below */
        t = (f_v - shape->N) * shape->inv_N_minus_1_exact;
    } else {
        t = (f_v - shape->N) / (shape->N - 1.0);
    }
    return (1.0 + t) / (1.0 - RW_FV_ECCENTRIC_SLOPE * shape->K * t);
}

/* F_SE = F_max (eps/eps_ref)^2 for eps > 0. */
double rw_muscle_tendon_force(const RwMuscleShape *shape, const RwMuscleParams *p, double l_se)
{
    const double eps = (l_se - p->l_slack) * p->inv_l_slack;
    double x;
    if (eps <= 0.0) {
        return 0.0;
    }
    x = eps * shape->inv_eps_ref;
    return p->F_max * x * x;
}

/* F_PE* = F_max ((l - 1)/w)^2 for l > 1 (multiplied by f_v in the balance). */
double rw_muscle_parallel_force(const RwMuscleShape *shape, const RwMuscleParams *p, double l_ce)
{
    const double x = (l_ce * p->inv_l_opt - 1.0) * shape->inv_w;
    return x > 0.0 ? p->F_max * x * x : 0.0;
}

/* F_BE = F_max ((l - (1 - w))/(w/2))^2 for l <= 1 - w. */
double rw_muscle_buffer_force(const RwMuscleShape *shape, const RwMuscleParams *p, double l_ce)
{
    const double x = (l_ce * p->inv_l_opt - (1.0 - shape->w)) * shape->inv_half_w;
    return x < 0.0 ? p->F_max * x * x : 0.0;
}

/* Force balance F_SE = (A F_max f_l + F_PE*) f_v - F_BE solved for f_v, then v_CE. */
void rw_muscle_evaluate(const RwMuscleShape *shape, const RwMuscleParams *p, double l_mtu,
                        const RwMuscleState *s, RwMuscleEval *e)
{
    const double l_ce = s->l_ce;
    const double F_se = rw_muscle_tendon_force(shape, p, l_mtu - l_ce);
    const double f_l = rw_force_length_fast(shape, l_ce * p->inv_l_opt);
    const double F_pe = rw_muscle_parallel_force(shape, p, l_ce);
    const double F_be = rw_muscle_buffer_force(shape, p, l_ce);
    const double denominator = s->activation * p->F_max * f_l + F_pe;
    double f_v = 0.0;
    if (denominator > RW_FV_DENOMINATOR_MIN) {
        f_v = (F_se + F_be) / denominator;
    }
    if (f_v > shape->N) {
        f_v = shape->N;
    }
    e->F_se = F_se;
    e->f_l = f_l;
    e->f_v = f_v;
    e->v_ce = rw_muscle_velocity_from_fv(shape, f_v) * p->v_scale;
}

/* Explicit Euler ([SEED] 2.3): dl_CE/dt = v_CE, dA/dt = (u - A)/tau. */
void rw_muscle_advance(const RwMuscleParams *p, double dt_over_tau, double u, double dt,
                       const RwMuscleEval *e, RwMuscleState *s)
{
    const double l_min = RW_L_CE_MIN_NORM * p->l_opt;
    s->l_ce += e->v_ce * dt;
    if (s->l_ce < l_min) {
        s->l_ce = l_min;
    }
    s->activation += dt_over_tau * (u - s->activation);
}

/* Residual of the static balance F_SE(l_mtu - l) - (a F_max f_l(l) + F_PE*(l) - F_BE(l)). */
static double rw_equilibrium_residual(const RwMuscleShape *shape, const RwMuscleParams *p,
                                      double l_mtu, double activation, double l_ce)
{
    const double active = activation * p->F_max * rw_muscle_force_length(shape, l_ce * p->inv_l_opt);
    return rw_muscle_tendon_force(shape, p, l_mtu - l_ce)
        - (active + rw_muscle_parallel_force(shape, p, l_ce) - rw_muscle_buffer_force(shape, p, l_ce));
}

/* Bisection on [0, l_mtu]: the residual is positive at l = 0 (buffer force) and negative at
 * l = l_mtu (slack tendon, positive CE force) for any sane geometry. 200 halvings reach the
 * resolution of a double, so the result is deterministic. */
int rw_muscle_equilibrium(const RwMuscleShape *shape, const RwMuscleParams *p, double l_mtu,
                          double activation, double *l_ce)
{
    double lo = 0.0;
    double hi = l_mtu;
    int i;
    if (!(l_mtu > 0.0) || rw_equilibrium_residual(shape, p, l_mtu, activation, lo) <= 0.0
        || rw_equilibrium_residual(shape, p, l_mtu, activation, hi) >= 0.0) {
        return -1;
    }
    for (i = 0; i < 200; i++) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) {
            break;
        }
        if (rw_equilibrium_residual(shape, p, l_mtu, activation, mid) > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    *l_ce = 0.5 * (lo + hi);
    return 0;
}
