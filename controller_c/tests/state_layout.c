/* Prints where state fields lie in a serialized FMI 2 FMU state, for tests/fmu/test_state_ranges.py, which
 * corrupts single fields and recomputes the checksum as the FMU does. The model is the last member of the
 * snapshot (fmi2_glue.c RwSnapshot), so a field's offset in the bytes is size - sizeof(RwModel) + offsetof.
 * Output: one "name offset" line per field, then "sizeof_model N". */
#include <stddef.h>
#include <stdio.h>

#include "model.h"

#define FIELD(name, member) printf("%s %lu\n", name, (unsigned long)offsetof(RwModel, member))

int main(void)
{
    FIELD("st.muscle.l_ce", st.muscle[RW_LEFT][RW_VAS].l_ce);
    FIELD("st.muscle.activation", st.muscle[RW_LEFT][RW_VAS].activation);
    FIELD("st.delays.sensor.buffer", st.delays[RW_RIGHT].sensor[0].buffer[1]);
    FIELD("st.limbs.state", st.limbs.state[RW_LEFT]);
    FIELD("st.energy", st.energy[RW_LEFT][RW_SOL]);
    FIELD("out.torque", out.torque[RW_RIGHT][RW_KNEE]);
    FIELD("st.theta_to", st.theta_to[RW_LEFT]);
    printf("sizeof_model %lu\n", (unsigned long)sizeof(RwModel));
    return 0;
}
