/* The generated variable table applied to a model, independent of FMI (shared by the FMI 2 and FMI 3
 * glue): the start values, and checks of everything that enters the model from outside: a value for one
 * variable of the table, all parameters and inputs at once, a whole model state (as restored
 * from an FMU state), and the checksum that serialized states carry. */
#ifndef RW_VALIDATE_H
#define RW_VALIDATE_H

#include <stddef.h>

#include "model.h"
#include "rw_variables.h"

RW_HIDDEN_BEGIN

/* m zeroed, then every variable with a start value set to it, and every CPG mixing alpha = 1 (pure feedback). */
void rw_set_start_values(RwModel *m);

/* value is finite and inside [v->min, v->max] (Boolean: 0 or 1); returns 0, or -1 with
 * "name = value ..." in msg. */
int rw_check_variable_value(const RwVariable *v, int type_is_boolean, double value, char *msg, size_t msg_size);

/* Every parameter and input of the variable table in m passes rw_check_variable_value, and the
 * parameters pass rw_model_check. */
int rw_check_parameters_and_inputs(const RwModel *m, char *msg, size_t msg_size);

/* The muscle sub-step (delay.neural_step over its whole number of sub-steps) is at most
 * muscle.tau_activation, so the explicit Euler activation update A += dt/tau (u - A) never overshoots
 * (A stays in [0, 1]); returns 0, or -1 with the reason in msg. The glue calls it before
 * rw_model_initialize; rw_model_validate for an initialised model. */
int rw_check_integration(const RwModel *m, char *msg, size_t msg_size);

/* Every Real output of the variable table in m is finite and every Integer output (limb states) within
 * its range; returns 0, or -1 with "output <name> = <value> ..." in msg. */
int rw_check_outputs(const RwModel *m, char *msg, size_t msg_size);

/* A whole model as it may be restored: parameters and inputs as above; if initialized (the model went
 * through rw_model_initialize), also rw_check_integration, every derived field equal to its recomputation from the parameters
 * and every state field in range: enumerations (limb states, CPG synchronisation flags), indices (delay
 * steps, internal step counter, touchdown steps), the doubles that index arrays (CPG phases in [0, 1]),
 * stimulations, activations and the CPG mixing alpha in [0, 1], CE lengths positive and below the bound
 * no reachable state exceeds, every other double finite, every output finite (rw_check_outputs), the
 * communication time within two neural steps of the grid time. Returns 0, or -1 with the first violation in msg. */
int rw_model_validate(const RwModel *m, int initialized, char *msg, size_t msg_size);

/* 64-bit checksum (FNV-1a over 8-byte words, then the tail bytes) of n bytes. */
unsigned long long rw_checksum(const void *data, size_t n);

RW_HIDDEN_END

#endif
