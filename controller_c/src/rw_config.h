/* Shared enumerations and capacities of the reflexwalk controller (no FMI here).
 * Muscle order, joint order and leg order follow docs/conventions.md. */
#ifndef RW_CONFIG_H
#define RW_CONFIG_H

/* Internal functions are hidden even when a tool (fmpy compile) builds the sources without
 * -fvisibility=hidden: only the fmi2* functions (declared with FMI2_Export) are exported. */
#if defined(__GNUC__) && !defined(_WIN32)
#define RW_HIDDEN_BEGIN _Pragma("GCC visibility push(hidden)")
#define RW_HIDDEN_END _Pragma("GCC visibility pop")
#else
#define RW_HIDDEN_BEGIN
#define RW_HIDDEN_END
#endif

enum { RW_LEFT = 0, RW_RIGHT = 1, RW_N_LEGS = 2 };
enum { RW_HIP = 0, RW_KNEE = 1, RW_ANKLE = 2, RW_N_JOINTS = 3 };
enum { RW_GLU = 0, RW_HF = 1, RW_HAM = 2, RW_VAS = 3, RW_GAS = 4, RW_SOL = 5, RW_TA = 6, RW_N_MUSCLES = 7 };

/* Muscle-joint pairs (model.md 3.4); HAM and GAS are bi-articular. */
enum {
    RW_PAIR_GLU_HIP = 0,
    RW_PAIR_HF_HIP,
    RW_PAIR_HAM_HIP,
    RW_PAIR_HAM_KNEE,
    RW_PAIR_VAS_KNEE,
    RW_PAIR_GAS_KNEE,
    RW_PAIR_GAS_ANKLE,
    RW_PAIR_SOL_ANKLE,
    RW_PAIR_TA_ANKLE,
    RW_N_PAIRS
};

/* Moment-arm model of a muscle-joint pair (parameter choice.moment_arm.<M>.<joint>). */
enum { RW_ARM_COSINE = 0, RW_ARM_CONSTANT = 1 };

/* Limb states (conventions.md). */
enum { RW_SW = 0, RW_ST = 1, RW_STEND = 2 };

/* One-way neural delay classes (model.md 4.3). */
enum { RW_DELAY_SHORT = 0, RW_DELAY_MEDIUM = 1, RW_DELAY_LONG = 2, RW_N_DELAY_CLASSES = 3 };

/* The 15 sensory interneurons of Table 1 of the paper, per leg. */
enum {
    RW_IN_SOL_SOL_FORCE = 0, /* SOL <- SOL force (MFF, stance) */
    RW_IN_TA_SOL_FORCE,      /* TA <- SOL force, inhibitory (stance) */
    RW_IN_GAS_GAS_FORCE,     /* GAS <- GAS force (stance) */
    RW_IN_VAS_VAS_FORCE,     /* VAS <- VAS force (stance) */
    RW_IN_TA_TA_LENGTH,      /* TA <- TA length (MLF, whole cycle) */
    RW_IN_HF_HF_LENGTH,      /* HF <- HF length (swing) */
    RW_IN_HF_HAM_LENGTH,     /* HF <- HAM length, inhibitory (swing) */
    RW_IN_HAM_HAM_FORCE,     /* HAM <- HAM force (swing) */
    RW_IN_GLU_GLU_FORCE,     /* GLU <- GLU force (swing) */
    RW_IN_HF_TRUNK,          /* HF <- load x trunk PD, inhibitory (stance) */
    RW_IN_HAM_TRUNK,         /* HAM <- load x trunk PD (stance) */
    RW_IN_GLU_TRUNK,         /* GLU <- load x trunk PD (stance) */
    RW_IN_VAS_CONTRA_LOAD,   /* VAS <- contralateral load, inhibitory (stance end) */
    RW_IN_HF_LEAN,           /* HF <- trunk lean at take-off (swing) */
    RW_IN_VAS_KNEE,          /* VAS <- knee over-extension, inhibitory (stance) */
    RW_N_INTERNEURONS
};

/* Raw sensor channels per leg, each with its own sensor->interneuron delay line. */
enum {
    RW_SEN_F_SOL = 0, RW_SEN_F_GAS, RW_SEN_F_VAS, RW_SEN_F_HAM, RW_SEN_F_GLU,
    RW_SEN_L_TA, RW_SEN_L_HF, RW_SEN_L_HAM,
    RW_SEN_LOAD, RW_SEN_PITCH, RW_SEN_PITCH_RATE, RW_SEN_LOAD_CONTRA,
    RW_SEN_KNEE_ANGLE, RW_SEN_KNEE_VELOCITY,
    RW_N_SENSORS
};

/* Capacity of one delay line in internal neural steps (a power of two). 10 ms one-way at a
 * neural step of 0.05 ms needs 200. */
#define RW_DELAY_CAPACITY 256

/* Stimulation bounds (model.md 3.1, [SEED] 2.1C). */
#define RW_STIM_MIN 0.01
#define RW_STIM_MAX 1.0

/* The communication-step base of muscle.substeps ("sub-steps per 1 ms"). */
#define RW_SUBSTEP_BASE 0.001

#endif
