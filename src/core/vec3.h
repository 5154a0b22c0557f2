#pragma once
#include <Eigen/Core>

namespace ohm {
using Vec3 = Eigen::Vector3d;  // metres unless stated otherwise
}
