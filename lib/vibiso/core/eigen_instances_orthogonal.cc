// The one instance of each of the Eigen singular value and orthogonal factorisations that vibiso
// uses (eigen_instances.h).
#include "vibiso/core/eigen_instances.h"

VIBISO_EIGEN_ORTHOGONAL_INSTANCES(VIBISO_EIGEN_INSTANCE)
