// Fuzz target: the drag study's parameter-file reader, canal::StudyParameters::parse_file
// (apps/common/study_parameters.cpp, a deal.II ParameterHandler) followed by get(), the
// validation and cross-checks that turn the entries into canal::StudyParams. A refused file
// throws dem::Error (or a deal.II ExceptionBase, a std::exception) with a message: the correct
// outcome. A crash, a sanitizer report, a hang or an allocation beyond the limit is a finding.
#include <cstdint>
#include <exception>

#include "fuzz_target_file.h"
#include "study_parameters.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz::InputFile file("fuzz_study_parameters.prm");
  const std::string& path = file.write(data, size);
  try {
    canal::StudyParameters prm;
    prm.parse_file(path);
    const canal::StudyParams p = prm.get();
    (void)p;
    fuzz::accepted();
  } catch (const std::exception& e) {
    fuzz::refused(e.what());
    // refused with a message (dem::Error and deal.II's ExceptionBase are std::exceptions)
  }
  return 0;
}
