// The one instance of each of the Eigen LU and Cholesky factorisations that vibiso uses
// (eigen_instances.h).
#include "vibiso/core/eigen_instances.h"

VIBISO_EIGEN_LU_INSTANCES(VIBISO_EIGEN_INSTANCE)
