#pragma once
// Basic types of the DEM engine: SI units throughout (m, kg, s, N).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace dem {

using Vec3 = Eigen::Vector3d;
using ParticleId = std::uint64_t;  ///< global, stable id, independent of storage order

/// Every error the engine raises: a message that names the input, its value and what is allowed
/// (bad input), or the step, time, particle and contact involved (a run that went wrong).
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace dem
