/* The C view of gaitopt's Ipopt layer: Ipopt's own C interface, plus the few functions of
 * ipopt_shim.cpp that the C interface lacks (reading the registry of Ipopt's options, so that an
 * option is checked before a solve without Ipopt printing anything; the BLAS thread count).
 * bindgen reads this file. */
#ifndef GAITOPT_IPOPT_SHIM_H
#define GAITOPT_IPOPT_SHIM_H

#include <stddef.h>
#include "IpStdCInterface.h"
/* Ipopt's linear-solver loader: LSL_setMA27 hands Ipopt the MA27 entry points of gaitopt's own
 * KKT solver (src/kkt/ma27.rs). */
#include "HSLLoader.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What kind of value a registered Ipopt option takes. */
enum gaitopt_option_kind {
  GAITOPT_OPTION_UNKNOWN = 0, /* no option of that name is registered */
  GAITOPT_OPTION_NUMBER = 1,
  GAITOPT_OPTION_INTEGER = 2,
  GAITOPT_OPTION_STRING = 3
};

/* The kind and the admissible range of one registered option. For an integer option both bounds
 * are inclusive (the strict flags are 0). */
struct gaitopt_option_info {
  int kind;
  int has_lower;
  int lower_strict;
  double lower;
  int has_upper;
  int upper_strict;
  double upper;
  /* 1 if Ipopt's own description marks the option "Unsupported" (some crash Ipopt 3.11). */
  int unsupported;
};

/* Fills *info for the option `name`. Returns 1 on success, 0 if the registry could not be read
 * (a C++ exception inside Ipopt); an unknown name is a success with kind GAITOPT_OPTION_UNKNOWN. */
int gaitopt_option_info(const char *name, struct gaitopt_option_info *info);

/* Whether `value` is an admissible setting of the string option `name` (Ipopt's own check: case
 * insensitive, free-form options accept anything). Returns 1 if admissible, 0 if not, -1 if the
 * option is unknown, not a string option, or the registry could not be read. */
int gaitopt_option_accepts_string(const char *name, const char *value);

/* Writes the admissible settings of the string option `name`, separated by ", ", into buffer
 * (at most capacity bytes including the terminating NUL, truncated if needed). Returns the length
 * of the whole list without NUL, or -1 if the option is unknown, not a string option, or the
 * registry could not be read. */
long gaitopt_option_valid_strings(const char *name, char *buffer, size_t capacity);

/* If the BLAS that Ipopt's MUMPS calls is OpenBLAS and neither OPENBLAS_NUM_THREADS nor
 * OMP_NUM_THREADS is set, makes it single-threaded (MUMPS's fronts here are too small for
 * threads, whose spinning and locking cost more than they bring). Returns 1 if it did, 0 if it
 * left the BLAS alone. */
int gaitopt_single_threaded_blas(void);

#ifdef __cplusplus
}
#endif

#endif
