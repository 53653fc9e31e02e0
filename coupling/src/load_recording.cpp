// Recording and one-way replay of the interface loads (load_recording.h).
#include "coupling/load_recording.h"

#include <structure/elastic_obstacle.h>

#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "coupling/interface_load.h"
#include "coupling/surface_wall.h"

namespace coupling {

namespace {

constexpr char kMagic[8] = {'A', 'V', 'L', 'O', 'A', 'D', 'S', '1'};

template <class T>
void put(std::ofstream& out, const T& v, std::uint64_t& bytes) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
  bytes += sizeof(T);
}

template <class T>
bool get(std::ifstream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  return bool(in);
}

}  // namespace

void LoadRecorder::open(const std::string& path, const InterfaceSurface& surface, double interval) {
  path_ = path;
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw dem::Error("load recording: cannot write '" + path + "'");
  bytes_ = 0;
  out_.write(kMagic, sizeof kMagic);
  bytes_ += sizeof kMagic;
  put(out_, interval, bytes_);
  put(out_, std::uint64_t(surface.reference.size()), bytes_);
  for (const dem::Vec3& X : surface.reference)
    for (int d = 0; d < 3; ++d) put(out_, X[d], bytes_);
}

void LoadRecorder::resume(const std::string& path, std::uint64_t bytes) {
  path_ = path;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size < bytes)
    throw dem::Error("load recording: '" + path + "' is missing or shorter (" +
                     std::to_string(ec ? 0 : size) + " bytes) than its checkpoint says (" +
                     std::to_string(bytes) + ")");
  std::filesystem::resize_file(path, bytes);
  out_.open(path, std::ios::binary | std::ios::app);
  if (!out_) throw dem::Error("load recording: cannot append to '" + path + "'");
  bytes_ = bytes;
}

void LoadRecorder::append(double t, const InterfaceImpulse& impulse) {
  const auto& J = impulse.vertex_impulses();
  std::uint64_t count = 0;
  for (const auto& j : J) count += j.isZero(0.0) ? 0 : 1;
  put(out_, t, bytes_);
  put(out_, count, bytes_);
  for (std::size_t i = 0; i < J.size(); ++i) {
    if (J[i].isZero(0.0)) continue;
    put(out_, std::uint32_t(i), bytes_);
    for (int d = 0; d < 3; ++d) put(out_, J[i][d], bytes_);
  }
}

std::uint64_t LoadRecorder::bytes() {
  out_.flush();
  if (!out_) throw dem::Error("load recording: writing '" + path_ + "' failed");
  return bytes_;
}

LoadRecording LoadRecording::read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw dem::Error("load recording: cannot read '" + path + "'");
  char magic[sizeof kMagic] = {};
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw dem::Error("load recording: '" + path + "' is not a load recording (tag AVLOADS1)");
  LoadRecording r;
  std::uint64_t n = 0;
  if (!get(in, r.interval) || !get(in, n) || !(r.interval > 0) || n > (1u << 26))
    throw dem::Error("load recording: '" + path + "' has a corrupt header");
  r.vertices.resize(n);
  for (auto& X : r.vertices)
    for (int d = 0; d < 3; ++d)
      if (!get(in, X[d])) throw dem::Error("load recording: '" + path + "' has a corrupt header");
  r.start.push_back(0);
  while (true) {
    double t = 0;
    std::uint64_t count = 0;
    if (!get(in, t)) break;  // the end
    if (!get(in, count) || count > n) {
      r.truncated = true;
      break;
    }
    std::vector<std::uint32_t> idx(count);
    std::vector<dem::Vec3> J(count);
    bool ok = true;
    for (std::uint64_t k = 0; k < count && ok; ++k) {
      ok = get(in, idx[k]) && idx[k] < n;
      for (int d = 0; d < 3 && ok; ++d) ok = get(in, J[k][d]);
    }
    if (!ok) {
      r.truncated = true;
      break;
    }
    r.t.push_back(t);
    r.vertex.insert(r.vertex.end(), idx.begin(), idx.end());
    r.impulse.insert(r.impulse.end(), J.begin(), J.end());
    r.start.push_back(r.vertex.size());
  }
  return r;
}

dem::Vec3 LoadRecording::total_impulse() const {
  dem::Vec3 s = dem::Vec3::Zero();
  for (const auto& J : impulse) s += J;
  return s;
}

LoadReplay::LoadReplay(const LoadRecording& recording, const structure::ElasticObstacle& target,
                       unsigned stride)
    : recording_(recording), stride_(stride), n_dofs_(target.n_dofs()) {
  if (stride == 0) throw dem::Error("load replay: stride = 0 is not allowed; it must be >= 1");
  s_start.push_back(0);
  on_surface.assign(recording.vertices.size(), 0);
  for (std::size_t i = 0; i < recording.vertices.size(); ++i) {
    const dem::Vec3& X = recording.vertices[i];
    try {
      const auto s = target.locate_on_surface(dealii::Point<3>(X[0], X[1], X[2]));
      for (std::size_t k = 0; k < s.dofs.size(); ++k) {
        s_dof.push_back(unsigned(s.dofs[k]));
        s_component.push_back(s.components[k]);
        s_weight.push_back(s.weights[k]);
      }
      on_surface[i] = 1;
    } catch (const std::invalid_argument&) {
      ++n_dropped_;
    }
    s_start.push_back(s_dof.size());
  }
}

dem::Vec3 LoadReplay::apply(std::size_t k, structure::ElasticObstacle& target) const {
  dealii::Vector<double> f(n_dofs_);
  dem::Vec3 applied = dem::Vec3::Zero();
  const std::size_t j0 = k * stride_, j1 = std::min(recording_.size(), j0 + stride_);
  const double duration = step_length();
  for (std::size_t j = j0; j < j1; ++j)
    for (std::size_t e = recording_.start[j]; e < recording_.start[j + 1]; ++e) {
      const std::size_t i = recording_.vertex[e];
      const dem::Vec3& J = recording_.impulse[e];
      if (on_surface[i]) applied += J;
      for (std::size_t s = s_start[i]; s < s_start[i + 1]; ++s)
        f[s_dof[s]] += s_weight[s] * J[s_component[s]] / duration;
    }
  target.set_nodal_loads(f);
  return applied;
}

double LoadReplay::end_time(std::size_t k) const {
  const std::size_t j = std::min(recording_.size(), (k + 1) * stride_) - 1;
  return recording_.t[j] + recording_.interval;
}

dem::Vec3 LoadReplay::dropped_impulse() const {
  dem::Vec3 s = dem::Vec3::Zero();
  for (std::size_t e = 0; e < recording_.vertex.size(); ++e)
    if (!on_surface[recording_.vertex[e]]) s += recording_.impulse[e];
  return s;
}

}  // namespace coupling
