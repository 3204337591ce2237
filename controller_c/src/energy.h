/* Metabolic power of one muscle: Bhargava et al. 2004 as used by the authors (model.md 5). */
#ifndef RW_ENERGY_H
#define RW_ENERGY_H

#include "muscle.h"

RW_HIDDEN_BEGIN

typedef struct {
    double activation_heat_slow;  /* [W/kg] 40 */
    double activation_heat_fast;  /* [W/kg] 133 */
    double maintenance_heat_slow; /* [W/kg] 74 */
    double maintenance_heat_fast; /* [W/kg] 111 */
    double shortening_heat;       /* [1] 0.25 */
    double tissue_density;        /* [kg/m3] 1060 */
    double specific_tension;      /* [N/m2] 250000 */
} RwEnergyParams;

/* Muscle mass m = density l_opt F_max / (sigma rho) (libnmm convention, model.md 5). */
double rw_muscle_mass(const RwEnergyParams *ep, const RwMuscleParams *p, double rho);

/* Stimulation-dependent part of the heat rates, computed once per neural step:
 * slow = f_ST sin(pi u/2), fast = (1 - f_ST)(1 - cos(pi u/2)). */
typedef struct {
    double activation_rate;  /* A_dot [W] */
    double maintenance_rate; /* M_dot / g(l) [W] */
} RwEnergyDrive;

void rw_energy_drive(const RwEnergyParams *ep, const RwMuscleParams *p, double mass, double u,
                     RwEnergyDrive *d);

/* Total metabolic power [W] at the evaluated state (never negative). */
double rw_metabolic_power(const RwEnergyParams *ep, const RwMuscleParams *p, const RwEnergyDrive *d,
                          const RwMuscleState *s, const RwMuscleEval *e);

RW_HIDDEN_END

#endif
