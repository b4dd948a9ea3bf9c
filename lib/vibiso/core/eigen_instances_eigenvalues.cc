// The one instance of each of the Eigen eigenvalue problems that vibiso uses (eigen_instances.h).
#include "vibiso/core/eigen_instances.h"

VIBISO_EIGEN_EIGENVALUE_INSTANCES(VIBISO_EIGEN_INSTANCE)
