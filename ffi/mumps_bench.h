/* MUMPS's C interface (Debian's libmumps-seq-dev, which coinor-libipopt-dev depends on), for
 * benches/kkt.rs only: it times MUMPS on the same KKT matrices as gaitopt's own solver. No library,
 * binary or test target links MUMPS directly. */
#include <dmumps_c.h>
