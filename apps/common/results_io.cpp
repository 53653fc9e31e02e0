#include "results_io.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace drag {

namespace {

using dem::Error;

// Every result file is written to path + ".tmp" and renamed to path when complete: a run killed
// or failing mid-write leaves the previous file (or none), never a half-written one.
std::ofstream open_for_writing(const std::string& path) {
  std::ofstream out(path + ".tmp");
  if (!out) throw Error("cannot open '" + path + ".tmp' for writing");
  out.precision(10);
  return out;
}

void finish(std::ofstream& out, const std::string& path) {
  out.close();
  if (!out) throw Error("error while writing '" + path + ".tmp' (disk full?)");
  if (std::rename((path + ".tmp").c_str(), path.c_str()) != 0)
    throw Error("cannot rename '" + path + ".tmp' to '" + path + "'");
}

// "nan" for NaN (numpy and Python's float() read it), the %g form with 10 digits otherwise.
std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Values of the CSV fields that are plain text must not break the table.
std::string csv_text(const std::string& s) {
  for (char c : s)
    if (c == ',' || c == '"' || c == '\n')
      throw Error("CSV label '" + s + "' contains a comma, a quote or a newline");
  return s;
}

}  // namespace

void write_columns_csv(const std::string& path, const std::vector<std::string>& header,
                       const std::vector<std::vector<double>>& columns) {
  if (header.size() != columns.size())
    throw Error("write_columns_csv('" + path + "'): " + std::to_string(header.size()) +
                " names but " + std::to_string(columns.size()) + " columns");
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c].size() != rows)
      throw Error("write_columns_csv('" + path + "'): column '" + header[c] + "' has " +
                  std::to_string(columns[c].size()) + " rows, the first has " +
                  std::to_string(rows));
  auto out = open_for_writing(path);
  for (std::size_t c = 0; c < header.size(); ++c) out << (c ? "," : "") << csv_text(header[c]);
  out << '\n';
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << fmt(columns[c][r]);
    out << '\n';
  }
  finish(out, path);
}

void write_force_history_csv(const std::string& path, const std::vector<double>& t,
                             const std::vector<double>& raw, const std::vector<double>& avg) {
  write_columns_csv(path, {"t_s", "F_raw_N", "F_avg_N"}, {t, raw, avg});
}

void write_thickness_csv(const std::string& path, const std::vector<ThicknessRow>& rows) {
  std::vector<std::vector<double>> cols(7);
  for (const auto& r : rows) {
    cols[0].push_back(r.ds_over_lo);
    cols[1].push_back(r.ds);
    cols[2].push_back(r.h_top);
    cols[3].push_back(r.h_top_std);
    cols[4].push_back(r.h_top_se);
    cols[5].push_back(r.t0);
    cols[6].push_back(r.t1);
  }
  write_columns_csv(path, {"ds_over_lo", "ds_m", "h_top_m", "h_top_std_m", "h_top_se_m",
                           "plateau_t0_s", "plateau_t1_s"}, cols);
}

void write_thickness_history_csv(const std::string& path, const std::vector<double>& t,
                                 const std::vector<double>& ds_over_lo,
                                 const std::vector<std::vector<double>>& h) {
  if (ds_over_lo.size() != h.size())
    throw Error("write_thickness_history_csv('" + path + "'): " +
                std::to_string(ds_over_lo.size()) + " windows but " + std::to_string(h.size()) +
                " series");
  std::vector<std::string> header{"t_s"};
  std::vector<std::vector<double>> cols{t};
  for (std::size_t i = 0; i < h.size(); ++i) {
    header.push_back("h_m_ds" + fmt(ds_over_lo[i]));
    cols.push_back(h[i]);
  }
  write_columns_csv(path, header, cols);
}

void write_velocity_profiles_csv(const std::string& path,
                                 const std::vector<VelocityProfileRecord>& records) {
  auto out = open_for_writing(path);
  out << "kind,ds_over_lo,y_m,ux_m_s,uy_m_s,uz_m_s,ux_std_m_s,grains\n";
  for (const auto& rec : records) {
    const std::string kind = csv_text(rec.kind);
    for (std::size_t k = 0; k < rec.mean.size(); ++k) {
      const dem::Vec3& u = rec.mean.mean[k];
      const double sd = k < rec.stddev.size() ? rec.stddev[k].x() : std::nan("");
      out << kind << ',' << fmt(rec.ds_over_lo) << ',' << fmt(rec.mean.centre(k)) << ','
          << fmt(u.x()) << ',' << fmt(u.y()) << ',' << fmt(u.z()) << ',' << fmt(sd) << ','
          << rec.mean.count[k] << '\n';
    }
  }
  finish(out, path);
}

void write_basal_profiles_csv(const std::string& path, double l_o,
                              const std::vector<VelocityProfileRecord>& records) {
  if (!(l_o > 0.0)) throw Error("write_basal_profiles_csv: l_o = " + fmt(l_o) + ": must be > 0");
  auto out = open_for_writing(path);
  out << "ds_over_lo,z_m,z_over_lo,ux_m_s,ux_std_m_s,grains\n";
  for (const auto& rec : records)
    for (std::size_t k = 0; k < rec.mean.size(); ++k) {
      const double z = rec.mean.centre(k);
      const double sd = k < rec.stddev.size() ? rec.stddev[k].x() : std::nan("");
      out << fmt(rec.ds_over_lo) << ',' << fmt(z) << ',' << fmt(z / l_o) << ','
          << fmt(rec.mean.mean[k].x()) << ',' << fmt(sd) << ',' << rec.mean.count[k] << '\n';
    }
  finish(out, path);
}

void write_solid_fraction_csv(const std::string& path,
                              const std::vector<SolidFractionRecord>& records) {
  auto out = open_for_writing(path);
  out << "ds_over_lo,y_m,phi,phi_std\n";
  for (const auto& rec : records)
    for (std::size_t k = 0; k < rec.mean.size(); ++k) {
      const double sd = k < rec.stddev.size() ? rec.stddev[k] : std::nan("");
      out << fmt(rec.ds_over_lo) << ',' << fmt(rec.mean.y(k)) << ',' << fmt(rec.mean.phi[k])
          << ',' << fmt(sd) << '\n';
    }
  finish(out, path);
}

// ---------------------------------------------------------------------------------------------

void Summary::put(const std::string& key, Value v) {
  for (auto& e : entries_)
    if (e.first == key) {
      e.second = std::move(v);
      return;
    }
  entries_.emplace_back(key, std::move(v));
}

void Summary::set(const std::string& key, const std::string& value) { put(key, value); }

namespace {
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}
}  // namespace

std::string to_json(const Summary& s) {
  std::ostringstream out;
  out << "{";
  bool first = true;
  for (const auto& [key, value] : s.entries()) {
    out << (first ? "\n  " : ",\n  ") << json_string(key) << ": ";
    if (const double* d = std::get_if<double>(&value))
      out << json_number(*d);
    else
      out << json_string(std::get<std::string>(value));
    first = false;
  }
  out << (first ? "}\n" : "\n}\n");
  return out.str();
}

void write_summary_json(const std::string& path, const Summary& s) {
  auto out = open_for_writing(path);
  out << to_json(s);
  finish(out, path);
}

}  // namespace drag
