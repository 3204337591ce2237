/* Layout of one entry of the generated variable tables (rw_variables.c). */
#ifndef RW_VARIABLE_TABLE_H
#define RW_VARIABLE_TABLE_H

#include <stddef.h>

#include "rw_config.h"

enum { RW_CAUSALITY_PARAMETER = 0, RW_CAUSALITY_INPUT, RW_CAUSALITY_OUTPUT };
enum { RW_VARIABILITY_FIXED = 0, RW_VARIABILITY_TUNABLE, RW_VARIABILITY_CONTINUOUS, RW_VARIABILITY_DISCRETE };

#define RW_HUGE 1.0e300

typedef struct {
    const char *name;
    int causality;
    int variability;
    size_t offset;    /* byte offset of the value in RwModel (double for Real, int otherwise) */
    int has_start;
    double start;
    double min;
    double max;
} RwVariable;

#endif
