#pragma once
// Internal: how the engine's error messages write a vector, "(x, y, z)".
#include <sstream>
#include <string>

#include "dem/types.h"

namespace dem::detail {

inline std::string vec_str(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return s.str();
}

}  // namespace dem::detail
