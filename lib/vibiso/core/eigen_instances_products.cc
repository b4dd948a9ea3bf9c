// The one instance of each of the Eigen matrix product kernels that vibiso uses
// (eigen_instances.h).
#include "vibiso/core/eigen_instances.h"

VIBISO_EIGEN_PRODUCT_INSTANCES(VIBISO_EIGEN_INSTANCE)
