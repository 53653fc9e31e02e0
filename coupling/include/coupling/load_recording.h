#pragma once
// Interface loads of a coupled run, recorded for one-way replays on any plate.
//
// Record j holds the coupling interval [t_j, t_j + H]: the impulses J_i the grains handed to the
// interface surface's vertices X_i over it (interface_load.h: J_i = sum_k b_i F_k dt), only the
// vertices with J_i != 0. Replayed on a plate (LoadReplay), each J_i / H becomes a point force
// at X_i, i.e. the nodal load f_s = sum_i w_s(X_i) J_i / H with the target plate's own stencil
// at X_i (ElasticObstacle::locate_on_surface). On the recording's own plate this is the two-way
// run's load exactly (the same stencils); on another discretization (refinement) or another
// plate of the same upstream face, the same vertex loads are applied to its field, so a
// refinement study or a design sweep sees one load history. The replay sums `stride`
// consecutive records into one structure step of stride H (impulses add). Vertices that lie
// off the target's surface (by more than its load_point_tolerance: e.g. a thinner plate's
// downstream face) are dropped and counted.
//
// One-way means the plate's motion does not act back on the grains: valid where the feedback is
// negligible (micrometre deflections of a stiff plate); the coupled run is the check.
//
// File (binary, little-endian as written): "AVLOADS1", H (double), the vertex count (uint64)
// and the X_i (3 doubles each); then the records, each t_j (double), the count (uint64) and
// that many (vertex index uint32, J 3 doubles). LoadRecorder appends and flushes; its size at a
// checkpoint is saved with it, and a resumed recorder truncates the file back to that size.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "dem/types.h"

namespace structure {
class ElasticObstacle;
}

namespace coupling {

class InterfaceImpulse;
struct InterfaceSurface;

class LoadRecorder {
 public:
  /// A new file (header written). Throws dem::Error naming the file when it cannot be written.
  void open(const std::string& path, const InterfaceSurface& surface, double interval);
  /// Continues `path` at `bytes` (a checkpoint's bytes()): the file is truncated there.
  void resume(const std::string& path, std::uint64_t bytes);
  void append(double t, const InterfaceImpulse& impulse);
  /// Flushes and returns the file's size (bytes), for the checkpoint.
  std::uint64_t bytes();
  bool is_open() const { return out_.is_open(); }

 private:
  std::string path_;
  std::ofstream out_;
  std::uint64_t bytes_ = 0;
};

struct LoadRecording {
  double interval = 0;               ///< H (s)
  std::vector<dem::Vec3> vertices;   ///< X_i (m, reference)
  std::vector<double> t;             ///< t_j (s, the recording run's clock)
  std::vector<std::size_t> start;    ///< record j: entries [start[j], start[j+1])
  std::vector<std::uint32_t> vertex;
  std::vector<dem::Vec3> impulse;    ///< N s

  /// Reads a file of LoadRecorder; dem::Error naming the file when it is not one (or is cut in
  /// the middle of a record: the complete records are kept and `truncated` set).
  static LoadRecording read(const std::string& path);
  std::size_t size() const { return t.size(); }
  bool truncated = false;
  /// Sum of all impulses (N s).
  dem::Vec3 total_impulse() const;
};

/// Replays a recording on a plate: the stencils of the X_i on the target's surface once, then
/// per structure step the nodal loads of `stride` records.
class LoadReplay {
 public:
  LoadReplay(const LoadRecording& recording, const structure::ElasticObstacle& target,
             unsigned stride);
  std::size_t steps() const { return (recording_.size() + stride_ - 1) / stride_; }
  double step_length() const { return stride_ * recording_.interval; }
  /// Sets the nodal loads of step k (mean force over it) on `target` (the constructor's) and
  /// returns the impulse they carry (N s: the step's records on the surface, in one pass).
  dem::Vec3 apply(std::size_t k, structure::ElasticObstacle& target) const;
  /// The recording time at the end of step k (s).
  double end_time(std::size_t k) const;
  std::size_t dropped_vertices() const { return n_dropped_; }
  dem::Vec3 dropped_impulse() const;

 private:
  const LoadRecording& recording_;
  unsigned stride_;
  // per recording vertex: entries [s_start[i], s_start[i+1]) of (dof, component, weight)
  std::vector<std::size_t> s_start;
  std::vector<unsigned> s_dof, s_component;
  std::vector<double> s_weight;
  std::vector<char> on_surface;
  std::size_t n_dropped_ = 0;
  unsigned n_dofs_ = 0;
};

}  // namespace coupling
