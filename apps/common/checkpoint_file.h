#pragma once
// File helpers shared by the apps' checkpoints and results: writes that go through a temporary
// file and a rename (a failure never destroys an older file), and opening a checkpoint whose
// first 8 bytes name its kind. The binary format itself is dem/binary_io.h.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "dem/types.h"

namespace apps_ckpt {

/// write(tmp) writes path + ".tmp", which is then renamed to path.
template <class F>
void atomic_write(const std::string& path, F write) {
  const std::string tmp = path + ".tmp";
  write(tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw dem::Error("cannot rename '" + tmp + "' to '" + path + "'");
}

/// A text file (e.g. parameters.prm) written through atomic_write.
inline void write_text(const std::string& path, const std::string& text) {
  atomic_write(path, [&](const std::string& tmp) {
    std::ofstream o(tmp);
    o << text;
    if (!o) throw dem::Error("cannot write '" + tmp + "'");
  });
}

/// The file of a stepped checkpoint part: dir/<what>-<step>.ckpt.
inline std::string step_file(const std::string& dir, const char* what, long step) {
  return dir + "/" + what + "-" + std::to_string(step) + ".ckpt";
}

/// Removes dir's <what>-<step>.ckpt files of other steps than `keep` (and the unnamed
/// <what>.ckpt of the earlier layout); call it only after the file that names `keep` is written.
inline void remove_other_steps(const std::string& dir, const char* what, long keep) {
  namespace fs = std::filesystem;
  const std::string prefix = std::string(what) + "-",
                    keep_name = fs::path(step_file(dir, what, keep)).filename().string();
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const bool stepped = name.rfind(prefix, 0) == 0 && name.size() > prefix.size() + 5 &&
                         name.compare(name.size() - 5, 5, ".ckpt") == 0;
    if ((stepped && name != keep_name) || name == std::string(what) + ".ckpt") {
      std::error_code ec;
      fs::remove(e.path(), ec);
    }
  }
}

/// Opens a checkpoint for --resume and checks its 8-byte magic; `what` names the kind in the
/// error ("a drag_study checkpoint").
inline std::ifstream open_checkpoint(const std::string& path, const char (&magic)[8],
                                     const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw dem::Error("--resume: no checkpoint '" + path + "' (run without --resume first)");
  char m[8];
  in.read(m, 8);
  if (!in || std::string(m, 8) != std::string(magic, 8))
    throw dem::Error("--resume: '" + path + "' is not " + what);
  return in;
}

}  // namespace apps_ckpt
