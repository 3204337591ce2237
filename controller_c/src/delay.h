/* Exact delay lines at the internal neural step (ring buffers inside the instance). */
#ifndef RW_DELAY_H
#define RW_DELAY_H

#include "rw_config.h"

RW_HIDDEN_BEGIN

typedef struct {
    double buffer[RW_DELAY_CAPACITY];
    int steps; /* delay in internal steps, 0 <= steps < RW_DELAY_CAPACITY */
} RwDelayLine;

/* Sets the delay and fills the whole history with value (lines start with the initial signal). */
void rw_delay_reset(RwDelayLine *line, int steps, double value);

/* Writes the sample of internal step k and returns the sample of step k - steps. */
double rw_delay_push(RwDelayLine *line, long long k, double value);

RW_HIDDEN_END

#endif
