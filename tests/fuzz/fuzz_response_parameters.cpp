// Fuzz target: the structural-response study's parameter-file reader,
// structural_response::Parameters::parse_file (apps/structural_response/response_parameters.cpp,
// the drag study's entries plus Structure, Coupling and Response in one deal.II
// ParameterHandler) followed by get(), the validation that turns them into ResponseParams. A
// refused file throws dem::Error (or a deal.II ExceptionBase, a std::exception) with a message:
// the correct outcome. A crash, a sanitizer report, a hang or an allocation beyond the limit is a
// finding.
#include <cstdint>
#include <exception>

#include "fuzz_target_file.h"
#include "response_parameters.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz::InputFile file("fuzz_response_parameters.prm");
  const std::string& path = file.write(data, size);
  try {
    structural_response::Parameters prm;
    prm.parse_file(path);
    const structural_response::ResponseParams p = prm.get();
    (void)p;
    fuzz::accepted();
  } catch (const std::exception& e) {
    fuzz::refused(e.what());
    // refused with a message (dem::Error and deal.II's ExceptionBase are std::exceptions)
  }
  return 0;
}
