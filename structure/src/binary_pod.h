// Plain-old-data values to and from the structure's binary states (save_state / load_state),
// native byte order. Internal to structure/src.
#pragma once

#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

namespace structure::binary
{
  template <class T>
  void
  write_pod(std::ostream &out, const T &v)
  {
    out.write(reinterpret_cast<const char *>(&v), sizeof(T));
  }

  /// Throws std::runtime_error "structure: load_state: <what> is truncated" at the end of input.
  template <class T>
  void
  read_pod(std::istream &in, T &v, const char *what = "the state")
  {
    in.read(reinterpret_cast<char *>(&v), sizeof(T));
    if (!in)
      throw std::runtime_error(std::string("structure: load_state: ") + what + " is truncated");
  }
} // namespace structure::binary
