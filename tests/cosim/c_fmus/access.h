/* ACCESS(m, name): return model_access's status from the calling get or set
 * unless it is OK (0 in FMI 2.0 and 3.0); shared by fmu_core.h and fmu3_core.h. */
#define ACCESS(m, name)                              \
    do {                                             \
        int s_ = model_access(m, name);              \
        if (s_ != 0) return s_;                      \
    } while (0)
