// Fuzz target: the DEM engine's checkpoint reader, dem::Simulation::load_checkpoint
// (dem/src/checkpoint.cpp, format dem/include/dem/binary_io.h), loading into the fixed scene of
// fuzz_scene.h. A refused file throws dem::Error with a message (the correct outcome); a crash,
// a sanitizer report, a hang or an allocation beyond libFuzzer's limit is a finding.
#include <cstdint>

#include "dem/simulation.h"
#include "fuzz_scene.h"
#include "fuzz_target_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz::InputFile file("fuzz_dem_checkpoint");
  const std::string& path = file.write(data, size);
  dem::Simulation sim = fuzz::checkpoint_scene();
  try {
    sim.load_checkpoint(path);
    fuzz::accepted();
  } catch (const dem::Error& e) {
    fuzz::refused(e.what());  // refused with a message
  }
  return 0;
}
