#include "vtk_output.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTypeUInt64Array.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkZLibDataCompressor.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>

#include "dem/types.h"

namespace apps_vtk {

namespace {

template <class T>
using Ptr = vtkSmartPointer<T>;

void write_polydata(const std::string& path, vtkPolyData* pd) {
  const std::string tmp = path + ".tmp";
  auto w = Ptr<vtkXMLPolyDataWriter>::New();
  w->SetFileName(tmp.c_str());
  w->SetInputData(pd);
  w->SetDataModeToBinary();
  w->SetCompressor(Ptr<vtkZLibDataCompressor>::New());
  if (w->Write() != 1) throw dem::Error("cannot write VTK file '" + tmp + "'");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw dem::Error("cannot rename '" + tmp + "' to '" + path + "'");
}

Ptr<vtkDoubleArray> double_array(const char* name, int components) {
  auto a = Ptr<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  return a;
}

// Polygons with the traction cell data written by write_obstacle_vtp and write_surface_vtp.
struct TractionCells {
  Ptr<vtkPoints> points = Ptr<vtkPoints>::New();
  Ptr<vtkCellArray> polys = Ptr<vtkCellArray>::New();
  Ptr<vtkDoubleArray> p_now, s_now, p_avg, s_avg, normal = double_array("normal", 3);
  TractionCells(const char* pressure_mean, const char* shear_mean)
      : p_now(double_array("pressure", 1)), s_now(double_array("shear_traction", 3)),
        p_avg(double_array(pressure_mean, 1)), s_avg(double_array(shear_mean, 3)) {
    points->SetDataTypeToDouble();
  }
  void add_values(double p, const dem::Vec3& s, double pm, const dem::Vec3& sm, const dem::Vec3& n) {
    p_now->InsertNextValue(p);
    s_now->InsertNextTuple(s.data());
    p_avg->InsertNextValue(pm);
    s_avg->InsertNextTuple(sm.data());
    normal->InsertNextTuple(n.data());
  }
  void write(const std::string& path) {
    auto pd = Ptr<vtkPolyData>::New();
    pd->SetPoints(points);
    pd->SetPolys(polys);
    for (auto* a : {p_now.Get(), s_now.Get(), p_avg.Get(), s_avg.Get(), normal.Get()})
      pd->GetCellData()->AddArray(a);
    write_polydata(path, pd);
  }
};

}  // namespace

std::array<BoxFace, 6> box_faces(const dem::Box& b) {
  std::array<BoxFace, 6> f;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, c = (k + 2) % 3;
    for (int s = 0; s < 2; ++s) {
      const double sign = s ? 1.0 : -1.0;
      BoxFace& face = f[2 * k + s];
      face.normal = sign * b.rot.col(k);
      face.area = 4 * b.half[a] * b.half[c];
      const double ua[4] = {-1, 1, 1, -1}, uc[4] = {-1, -1, 1, 1};
      for (int q = 0; q < 4; ++q) {
        dem::Vec3 l;
        l[k] = sign * b.half[k];
        // counter-clockwise seen from outside
        l[a] = (sign > 0 ? ua[q] : uc[q]) * b.half[a];
        l[c] = (sign > 0 ? uc[q] : ua[q]) * b.half[c];
        face.corners[q] = b.centre + b.rot * l;
      }
    }
  }
  return f;
}

int box_face_of(const dem::Box& b, const dem::Vec3& point) {
  const dem::Vec3 l = b.rot.transpose() * (point - b.centre);
  int best = 0;
  double r = -1;
  for (int k = 0; k < 3; ++k) {
    const double q = std::abs(l[k]) / b.half[k];
    if (q > r) r = q, best = k;
  }
  return 2 * best + (l[best] > 0 ? 1 : 0);
}

std::array<FaceTraction, 6> face_tractions(const dem::Box& b,
                                           const std::vector<dem::WallContactRecord>& rec) {
  const auto faces = box_faces(b);
  std::array<FaceTraction, 6> t;
  for (const auto& c : rec) {
    const int k = box_face_of(b, c.point);
    const dem::Vec3& n = faces[k].normal;
    const double fn = c.force.dot(n);
    t[k].pressure -= fn;
    t[k].shear += c.force - fn * n;
  }
  for (int k = 0; k < 6; ++k) {
    t[k].pressure /= faces[k].area;
    t[k].shear /= faces[k].area;
  }
  return t;
}

void write_particles_vtp(const std::string& path, const dem::ParticleStore& p) {
  const vtkIdType n = vtkIdType(p.size());
  auto pts = Ptr<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(n);
  auto verts = Ptr<vtkCellArray>::New();
  auto radius = Ptr<vtkDoubleArray>::New();
  radius->SetName("radius");
  radius->SetNumberOfTuples(n);
  auto vel = Ptr<vtkDoubleArray>::New();
  vel->SetName("velocity");
  vel->SetNumberOfComponents(3);
  vel->SetNumberOfTuples(n);
  auto cnt = Ptr<vtkIntArray>::New();
  cnt->SetName("contacts");
  cnt->SetNumberOfTuples(n);
  auto id = Ptr<vtkTypeUInt64Array>::New();
  id->SetName("id");
  id->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n; ++i) {
    pts->SetPoint(i, p.x[i].data());
    verts->InsertNextCell(1, &i);
    radius->SetValue(i, p.r[i]);
    vel->SetTuple(i, p.v[i].data());
    cnt->SetValue(i, i < vtkIdType(p.contacts.size()) ? p.contacts[i] : 0);
    id->SetValue(i, p.id[i]);
  }
  auto pd = Ptr<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetVerts(verts);
  pd->GetPointData()->AddArray(radius);
  pd->GetPointData()->AddArray(vel);
  pd->GetPointData()->AddArray(cnt);
  pd->GetPointData()->AddArray(id);
  pd->GetPointData()->SetActiveScalars("radius");
  write_polydata(path, pd);
}

void write_obstacle_vtp(const std::string& path, const dem::Box& b,
                        const std::array<FaceTraction, 6>& now,
                        const std::array<FaceTraction, 6>& mean) {
  const auto faces = box_faces(b);
  TractionCells cells("pressure_steady_mean", "shear_traction_steady_mean");
  for (int k = 0; k < 6; ++k) {
    vtkIdType ids[4];
    for (int q = 0; q < 4; ++q) ids[q] = cells.points->InsertNextPoint(faces[k].corners[q].data());
    cells.polys->InsertNextCell(4, ids);
    cells.add_values(now[k].pressure, now[k].shear, mean[k].pressure, mean[k].shear,
                     faces[k].normal);
  }
  cells.write(path);
}

void write_surface_vtp(const std::string& path, const std::vector<dem::Vec3>& vertices,
                       const std::vector<std::array<int, 3>>& triangles,
                       const SurfaceTractions& t) {
  const std::size_t n = triangles.size();
  if (t.pressure.size() != n || t.pressure_mean.size() != n || t.shear.size() != n ||
      t.shear_mean.size() != n || t.normal.size() != n)
    throw dem::Error("write_surface_vtp: " + std::to_string(n) +
                     " triangles but traction arrays of other sizes ('" + path + "')");
  TractionCells cells("pressure_mean", "shear_traction_mean");
  for (const auto& v : vertices) cells.points->InsertNextPoint(v.data());
  for (std::size_t k = 0; k < n; ++k) {
    const vtkIdType ids[3] = {triangles[k][0], triangles[k][1], triangles[k][2]};
    cells.polys->InsertNextCell(3, ids);
    cells.add_values(t.pressure[k], t.shear[k], t.pressure_mean[k], t.shear_mean[k], t.normal[k]);
  }
  cells.write(path);
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& items) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream o(tmp);
    if (!o) throw dem::Error("cannot write '" + tmp + "'");
    o << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
    o << std::setprecision(10);
    for (const auto& [t, f] : items)
      o << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\"" << f << "\"/>\n";
    o << "  </Collection>\n</VTKFile>\n";
    if (!o) throw dem::Error("writing '" + tmp + "' failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw dem::Error("cannot rename '" + tmp + "' to '" + path + "'");
}

}  // namespace apps_vtk
