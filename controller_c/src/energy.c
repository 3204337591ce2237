#include "energy.h"

#include <math.h>

#define RW_HALF_PI 1.57079632679489661923

double rw_muscle_mass(const RwEnergyParams *ep, const RwMuscleParams *p, double rho)
{
    return ep->tissue_density * p->l_opt * p->F_max / (ep->specific_tension * rho);
}

void rw_energy_drive(const RwEnergyParams *ep, const RwMuscleParams *p, double mass, double u,
                     RwEnergyDrive *d)
{
    const double slow = p->slow_twitch_fraction * sin(RW_HALF_PI * u);
    const double fast = (1.0 - p->slow_twitch_fraction) * (1.0 - cos(RW_HALF_PI * u));
    d->activation_rate = mass * (ep->activation_heat_slow * slow + ep->activation_heat_fast * fast);
    d->maintenance_rate = mass * (ep->maintenance_heat_slow * slow + ep->maintenance_heat_fast * fast);
}

/* Maintenance length dependence g(l): 0.5, l, -2l + 3, 0 (model.md 5). */
static double rw_maintenance_length_factor(double l)
{
    if (l < 0.0) {
        return 0.0;
    }
    if (l <= 0.5) {
        return 0.5;
    }
    if (l <= 1.0) {
        return l;
    }
    if (l <= 1.5) {
        return -2.0 * l + 3.0;
    }
    return 0.0;
}

/* E_dot = A_dot + M_dot + S_dot + W_dot; S_dot = 0.25 F_SE v_short, W_dot = F_CE,active v_short,
 * both only while shortening (v_short = -v_CE > 0), so every term is >= 0. */
double rw_metabolic_power(const RwEnergyParams *ep, const RwMuscleParams *p, const RwEnergyDrive *d,
                          const RwMuscleState *s, const RwMuscleEval *e)
{
    double power = d->activation_rate + d->maintenance_rate * rw_maintenance_length_factor(s->l_ce / p->l_opt);
    const double v_short = -e->v_ce;
    if (v_short > 0.0) {
        const double f_active = s->activation * p->F_max * e->f_l * e->f_v;
        power += ep->shortening_heat * e->F_se * v_short + (f_active > 0.0 ? f_active * v_short : 0.0);
    }
    return power;
}
