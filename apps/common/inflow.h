#pragma once
// The inflow of a flow through a section, recorded once and replayed as the inflow of a shorter
// domain (the obstacle sweep: the flow upstream of the obstacle's influence zone does not depend
// on the obstacle).
//
// Recording: InflowRecorder::observe, called at chosen steps, records every grain whose centre
// passed the section x = x_s in +x since the previous call (x_prev < x_s <= x now, by grain id),
// once per grain (a grain knocked back upstream that crosses again is not recorded twice): the
// call's time, the grain's radius and material, and its position, velocity and angular velocity
// at that time. The record is therefore the grain's state at the first observation after
// it crossed, up to one observation interval late (at 3 m/s and every 1 ms, 3 mm past the section).
// Replay: InflowSource::inject, called at the replay's steps, adds each recorded grain whose time
// (shifted by the source's offset) has come, at its recorded state (a grain whose place is taken
// enters just upstream of it, touching the grains in its way, or waits). Called on the same schedule as
// the recording, every grain enters the replay at the state and the moment it had in the recorded
// run. What the replay cannot hold is the contact across the section: a grain past it no longer
// feels the grains behind it (dilute, rapid flows: little).
// File: "INFLOW02", then the section, the recorded run's time origin and step, and the grains in
// dem/binary_io.h (native byte order).
#include <cstdint>
#include <string>
#include <vector>

#include "dem/binary_io.h"
#include "dem/simulation.h"

namespace inflow {

struct Grain {
  double t = 0;  ///< s, the simulation time of the observation that recorded it
  double r = 0;  ///< m
  std::int32_t material = 0;
  std::int32_t unused = 0;  ///< no padding bytes in the file
  dem::Vec3 x, v, w;
};

struct Record {
  double section_x = 0;  ///< m
  double t_origin = 0;   ///< s: the recorded run's time origin (the drag study's gate opening)
  double dt = 0;         ///< s: the recorded run's time step (0: not given)
  std::vector<Grain> grains;  ///< in time order
};

class InflowRecorder {
 public:
  explicit InflowRecorder(double section_x);
  /// Records the grains of sim that crossed the section since the last call (none at the first
  /// call for grains never seen before: their previous position is taken as the current one).
  void observe(const dem::Simulation& sim);
  const Record& record() const { return rec_; }
  /// Replaces the state (a resumed run): the record so far and the last positions by id.
  void restore(Record rec, std::vector<double> last_x) {
    rec_ = std::move(rec);
    last_x_ = std::move(last_x);
  }
  const std::vector<double>& last_positions() const { return last_x_; }

 private:
  Record rec_;
  std::vector<double> last_x_;  ///< by particle id; NaN: not seen, +inf: recorded
};

/// Writes the record (through a temporary file and a rename).
void save(const std::string& path, const Record& rec);
/// Reads a record; an unreadable, truncated or corrupt file is a dem::Error naming it.
Record load(const std::string& path);

class InflowSource {
 public:
  /// Replays rec, a grain recorded at time t entering at simulation time t + time_shift. A grain
  /// whose place is taken (it would overlap a grain of the replay by more than max_overlap times
  /// the smaller radius: the replay's grains near the section need not be where the recorded
  /// run's were) enters at the nearest place upstream along -x where it only touches the grains
  /// in its way: x - s e_x, s the least shift, s = d_x + sqrt((r + r_q)^2 - d_y^2 - d_z^2) for
  /// each blocking grain q at d = x - x_q, repeated until no overlap beyond max_overlap remains;
  /// when s exceeds max_shift times its radius it waits for a later call instead; the others
  /// enter meanwhile. max_shift = 0: every blocked grain waits.
  InflowSource(Record rec, double time_shift, double max_overlap = 0.05, double max_shift = 0);
  /// Adds the grains whose entry time has come (<= sim.time() + half a step) and whose place is
  /// free; returns how many.
  std::size_t inject(dem::Simulation& sim);
  /// Grains still to come (waiting ones included).
  std::size_t pending() const { return rec_.grains.size() - entered_; }
  /// The grains that had to wait, and their total wait (s).
  std::size_t delayed() const { return delayed_; }
  double total_delay() const { return total_delay_; }
  /// The grains that entered upstream of their recorded place, and the sum of their shifts (m).
  std::size_t shifted() const { return shifted_; }
  double total_shift() const { return total_shift_; }
  /// Every grain that entered: its index in the record and the simulation time it entered at.
  const std::vector<std::pair<std::size_t, double>>& entries() const { return entries_; }
  const Record& record() const { return rec_; }
  /// The source's progress (a resumed run): which grains entered, wait, and when.
  void save_state(dem::io::Writer& w) const;
  void load_state(dem::io::Reader& r);

 private:
  Record rec_;
  double shift_ = 0, max_overlap_ = 0.05, max_shift_ = 0;
  std::size_t next_ = 0;              ///< the next grain not yet due
  std::vector<std::size_t> waiting_;  ///< due grains whose place was taken, in order
  std::vector<char> was_delayed_;
  std::vector<std::pair<std::size_t, double>> entries_;
  std::size_t entered_ = 0, delayed_ = 0, shifted_ = 0;
  double total_delay_ = 0, total_shift_ = 0;
};

}  // namespace inflow
