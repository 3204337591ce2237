#include "delay.h"

#define RW_DELAY_MASK (RW_DELAY_CAPACITY - 1)

void rw_delay_reset(RwDelayLine *line, int steps, double value)
{
    int i;
    line->steps = steps;
    for (i = 0; i < RW_DELAY_CAPACITY; i++) {
        line->buffer[i] = value;
    }
}

double rw_delay_push(RwDelayLine *line, long long k, double value)
{
    line->buffer[k & RW_DELAY_MASK] = value;
    return line->buffer[(k - line->steps) & RW_DELAY_MASK];
}
