#pragma once
// What the fuzz targets share: the input bytes as a file for the readers that take a path. One
// file per process (libFuzzer runs its jobs as processes), removed at exit.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fuzz {

class InputFile {
 public:
  explicit InputFile(const char* stem)
      : path_((std::filesystem::temp_directory_path() /
               (std::string(stem) + "." + std::to_string(::getpid())))
                  .string()) {}
  ~InputFile() { std::remove(path_.c_str()); }
  /// Writes the bytes and returns the path.
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    return path_;
  }

 private:
  std::string path_;
};

/// With AVAL_FUZZ_VERBOSE set, prints why the reader refused an input (to see what a corpus
/// reaches); silent otherwise (the fuzzer runs millions of inputs).
inline void refused(const char* what) {
  static const bool verbose = std::getenv("AVAL_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", what);
}
inline void accepted() {
  static const bool verbose = std::getenv("AVAL_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "accepted\n");
}

}  // namespace fuzz
