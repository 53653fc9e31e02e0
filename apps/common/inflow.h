#pragma once
// The inflow of a flow through a section, recorded once and replayed as the inflow of a shorter
// domain (the obstacle sweep: the flow upstream of the obstacle's influence zone does not depend
// on the obstacle).
//
// Recording: InflowRecorder::observe, called at chosen steps, records every grain whose centre
// passed the section x = x_s in +x since the previous call (x_prev < x_s <= x now, by grain id),
// once per grain (a grain knocked back upstream that crosses again is not recorded twice): the
// call's time, the grain's radius and material, and its position, velocity and angular velocity
// at that time (up to one observation interval late: at 3 m/s and every 1e-4 s, 0.3 mm past the
// section). With a slab length L > 0 each call also records a frame: the id and state of every
// grain in the slab x_s - L <= x < x_s just upstream of the section.
// Replay, two modes (InflowSource):
//  * crossings: each recorded crossing grain enters, at its recorded time and state, into the
//    replay (a grain whose place is taken enters just upstream of it, touching the grains in its
//    way, or waits). The replay then lacks the contacts across the section: a grain past it no
//    longer feels the grains behind it, and a dense flow's front at the section spreads back
//    into the places of the next grains (they wait, and the flux falls behind the record).
//  * slab: at each call the slab's grains take the frame's recorded states (a grain new to the
//    slab is added), and between calls they move under their contacts like any grain; a grain
//    that left the slab downstream (it crossed the section in the recorded run) is no longer
//    set and goes on freely. The flow past the section is then pushed by the recorded grains
//    behind it, as in the full run. Frames must be replayed on the recording's schedule (a frame
//    whose time passes without a call within half a step of it is skipped, and counted).
// File: "INFLOW03", then the section, the recorded run's time origin and step, the crossing
// grains, the slab length and the frames, in dem/binary_io.h (native byte order).
#include <cstdint>
#include <string>
#include <utility>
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

/// A grain of the slab upstream of the section at one observation.
struct SlabGrain {
  std::uint32_t id = 0;  ///< the recorded run's particle id
  std::int32_t material = 0;
  double r = 0;  ///< m
  dem::Vec3 x, v, w;
};

/// One observation of the slab: its grains are Record::slab[begin, next frame's begin).
struct SlabFrame {
  double t = 0;  ///< s, the recorded run's time
  std::uint64_t begin = 0;
};

struct Record {
  double section_x = 0;  ///< m
  double t_origin = 0;   ///< s: the recorded run's time origin (the drag study's gate opening)
  double dt = 0;         ///< s: the recorded run's time step (0: not given)
  std::vector<Grain> grains;  ///< in time order
  double slab_length = 0;     ///< m; 0: no frames
  std::vector<SlabFrame> frames;  ///< in time order
  std::vector<SlabGrain> slab;
  /// The grains of frame f.
  std::pair<const SlabGrain*, const SlabGrain*> frame(std::size_t f) const {
    const std::size_t e = f + 1 < frames.size() ? frames[f + 1].begin : slab.size();
    return {slab.data() + frames[f].begin, slab.data() + e};
  }
};

/// The record in the dem/binary_io.h format (the file's body, and a study checkpoint's part).
void write_record(dem::io::Writer& w, const Record& rec);
/// Reads and checks it (a corrupt record is the reader's corrupt()).
Record read_record(dem::io::Reader& r);

class InflowRecorder {
 public:
  /// slab_length > 0: each call also records the slab x_s - slab_length <= x < x_s.
  explicit InflowRecorder(double section_x, double slab_length = 0);
  /// Records the grains of sim that crossed the section since the last call (none at the first
  /// call for grains never seen before: their previous position is taken as the current one),
  /// and the slab's frame.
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

enum class ReplayMode { kCrossings, kSlab };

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
  /// kSlab: the record's frames drive the slab instead (the record must hold frames; the
  /// crossing grains then only describe the recorded flux).
  InflowSource(Record rec, double time_shift, double max_overlap = 0.05, double max_shift = 0,
               ReplayMode mode = ReplayMode::kCrossings);
  /// crossings: adds the grains whose entry time has come (<= sim.time() + half a step) and whose
  /// place is free; slab: applies the frame due now (within half a step), adding the slab's new
  /// grains. Returns how many grains were added.
  std::size_t inject(dem::Simulation& sim);
  ReplayMode mode() const { return mode_; }
  /// Grains still to come: crossing grains not entered (waiting ones included), or the slab's
  /// grains never added yet.
  std::size_t pending() const { return total_ - entered_; }
  /// slab: frames applied, and those whose time passed without a call at it.
  std::size_t frames_applied() const { return applied_; }
  std::size_t frames_skipped() const { return skipped_; }
  /// slab: grains of a frame whose replay grain had left the domain (not set again).
  std::size_t lost() const { return lost_; }
  /// The grains that had to wait, and their total wait (s).
  std::size_t delayed() const { return delayed_; }
  double total_delay() const { return total_delay_; }
  /// The grains that entered upstream of their recorded place, and the sum of their shifts (m).
  std::size_t shifted() const { return shifted_; }
  double total_shift() const { return total_shift_; }
  /// Every grain that entered: its index in the record (crossings: in grains, slab: in slab, its
  /// first frame) and the simulation time it entered at.
  const std::vector<std::pair<std::size_t, double>>& entries() const { return entries_; }
  const Record& record() const { return rec_; }
  /// The source's progress (a resumed run): which grains entered, wait, and when.
  void save_state(dem::io::Writer& w) const;
  void load_state(dem::io::Reader& r);

 private:
  std::size_t inject_crossings(dem::Simulation& sim);
  std::size_t drive_slab(dem::Simulation& sim);

  Record rec_;
  double shift_ = 0, max_overlap_ = 0.05, max_shift_ = 0;
  ReplayMode mode_ = ReplayMode::kCrossings;
  std::size_t total_ = 0;  ///< grains the replay adds in all
  // slab: the next frame, the replay's id of each recorded id (-1: not added yet)
  std::size_t frame_ = 0, applied_ = 0, skipped_ = 0, lost_ = 0;
  std::vector<std::int64_t> replay_id_;
  std::size_t next_ = 0;              ///< the next grain not yet due
  std::vector<std::size_t> waiting_;  ///< due grains whose place was taken, in order
  std::vector<char> was_delayed_;
  std::vector<std::pair<std::size_t, double>> entries_;
  std::size_t entered_ = 0, delayed_ = 0, shifted_ = 0;
  double total_delay_ = 0, total_shift_ = 0;
};

}  // namespace inflow
