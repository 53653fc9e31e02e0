// The drag study's bad inputs, one check each (the catalogue in docs/reliability.md): a missing or
// truncated parameter file, a scene with no particles, an obstacle outside the canal, a time step
// above the engine's bound, out-of-range and contradictory entries. Each is refused when the
// parameters are read (StudyParameters::get, before a scene is built or a file written), with an
// error that names the entry, the value and what is allowed.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "dem/simulation.h"
#include "study_parameters.h"

namespace {

/// The error of reading the quick preset with these --set assignments ("" when none).
std::string error_of(std::initializer_list<std::string> sets) {
  canal::StudyParameters prm;
  try {
    prm.apply_preset("quick");
    for (const auto& s : sets) prm.set(s);
    prm.get();
  } catch (const dem::Error& e) {
    return e.what();
  }
  return "";
}

void expect_words(const std::string& what, std::initializer_list<std::string> words) {
  ASSERT_FALSE(what.empty()) << "no error; expected one naming " << *words.begin();
  for (const auto& w : words) EXPECT_NE(what.find(w), std::string::npos) << what;
}

}  // namespace

TEST(BadInputCatalogue, ParameterFiles) {
  canal::StudyParameters prm;
  try {
    prm.parse_file("/nonexistent/study.prm");
    ADD_FAILURE() << "a missing parameter file was accepted";
  } catch (const dem::Error& e) {
    expect_words(e.what(), {"cannot open parameter file", "/nonexistent/study.prm"});
  }
  // truncated: a subsection opened and never closed
  const std::string path = ::testing::TempDir() + "truncated.prm";
  { std::ofstream(path) << "subsection Obstacle\n  set Height = 0.03\n"; }
  try {
    prm.parse_file(path);
    ADD_FAILURE() << "a truncated parameter file was accepted";
  } catch (const dem::Error& e) {
    expect_words(e.what(), {"parameter file '" + path + "'"});
  }
  // a value of the wrong kind in a file
  { std::ofstream(path) << "subsection Obstacle\n  set Height = tall\nend\n"; }
  try {
    prm.parse_file(path);
    ADD_FAILURE() << "a non-numeric height was accepted";
  } catch (const dem::Error& e) {
    expect_words(e.what(), {"Height", "tall"});
  }
  std::remove(path.c_str());
}

TEST(BadInputCatalogue, SceneEntries) {
  // a scene with no particles: no count and no fill volume
  expect_words(error_of({"Grains/Number of particles=0", "Grains/Fill volume=0"}),
               {"fill_volume", "0"});
  // the obstacle outside the canal: past its end, wider than it, taller than its walls
  expect_words(error_of({"Obstacle/Distance from canal end=0.7"}), {"face_from_end", "0.7"});
  expect_words(error_of({"Obstacle/Width=0.3"}), {"l_o", "0.3", "width"});
  expect_words(error_of({"Obstacle/Height=0.3"}), {"h_o", "0.3", "wall_height"});
  // a bead too large for the canal
  expect_words(error_of({"Grains/Mean radius=0.03"}), {"radius", "0.03", "width/10"});
  // range of a pattern, named with its entry
  expect_words(error_of({"Canal/Slope=95"}), {"Canal/Slope", "95"});
  expect_words(error_of({"Grains/Fill solid fraction=0.9"}), {"Fill solid fraction", "0.9"});
}

TEST(BadInputCatalogue, TimeStepAboveTheEngineBound) {
  const double bound = dem::SimulationParams{}.max_dt_fraction;
  expect_words(error_of({"Time/Time step fraction=" + std::to_string(2 * bound)}),
               {"Time step fraction", std::to_string(2 * bound).substr(0, 3)});
  EXPECT_EQ(error_of({"Time/Time step fraction=" + std::to_string(bound)}), "");
}

TEST(BadInputCatalogue, ContradictoryEntries) {
  expect_words(error_of({"Obstacle/Shape=45deg", "Obstacle/Distance from canal end=0.02"}),
               {"inconsistent parameters", "Obstacle/Distance from canal end", "Obstacle/Width"});
  expect_words(error_of({"Time/Deposition minimum time=0.5"}),
               {"inconsistent parameters", "Deposition minimum time", "Deposition maximum time"});
  // (a flow zone long enough that the window's reach past the gate is not the first complaint)
  expect_words(error_of({"Canal/Flow zone length=1.0", "Measurements/Window side=45"}),
               {"inconsistent parameters", "Window side", "Canal/Width"});
}
