#pragma once
// ParaView output of both apps: particles as vtkPolyData points (point data: radius for glyph
// scaling, velocity, contact count, id) and the obstacle's surface (its box faces as polygons,
// cell data: pressure and shear traction), written with vtkXMLPolyDataWriter (binary, zlib
// compressed), each file written to a temporary name then renamed; plus the .pvd series index
// (real simulated times), rewritten after each snapshot.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "dem/particles.h"
#include "dem/walls.h"

namespace apps_vtk {

/// Traction on one face of the obstacle box: pressure (Pa, positive in compression) and the
/// tangential traction vector (Pa), from the recorded contacts.
struct FaceTraction {
  double pressure = 0;
  dem::Vec3 shear = dem::Vec3::Zero();
};

/// Faces of a box: id 2k + (sign > 0) for the local axis k; area, outward normal, 4 corners.
struct BoxFace {
  dem::Vec3 normal;
  double area = 0;
  std::array<dem::Vec3, 4> corners;
};
std::array<BoxFace, 6> box_faces(const dem::Box& b);
/// Face id of a point on (or near) the box surface.
int box_face_of(const dem::Box& b, const dem::Vec3& point);
/// Per-face traction from wall contact records (force by the particles on the wall).
std::array<FaceTraction, 6> face_tractions(const dem::Box& b,
                                           const std::vector<dem::WallContactRecord>& rec);

void write_particles_vtp(const std::string& path, const dem::ParticleStore& p);
/// Writes the box with two cell-data sets: instantaneous and averaged tractions.
void write_obstacle_vtp(const std::string& path, const dem::Box& b,
                        const std::array<FaceTraction, 6>& now,
                        const std::array<FaceTraction, 6>& mean);
/// A triangulated surface (e.g. the elastic obstacle's DEM wall, deformed) with per-triangle cell
/// data: contact pressure (Pa, positive in compression) and shear traction vector (Pa), each
/// instantaneous ("pressure", "shear_traction") and averaged since the previous snapshot
/// ("pressure_mean", "shear_traction_mean"), and the outward normal.
struct SurfaceTractions {
  std::vector<double> pressure, pressure_mean;
  std::vector<dem::Vec3> shear, shear_mean, normal;
};
void write_surface_vtp(const std::string& path, const std::vector<dem::Vec3>& vertices,
                       const std::vector<std::array<int, 3>>& triangles,
                       const SurfaceTractions& t);

/// .pvd index of (time, relative file name) entries.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& items);

}  // namespace apps_vtk
