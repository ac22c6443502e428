#include "io/vtk_output.hpp"

#include "engine/contact_view.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/os.h>
#include <stdexcept>

namespace grainlab {

VtkSeries::VtkSeries(std::string directory, std::vector<Vec3> reference_by_id)
    : dir_(std::move(directory) + "/vtk"), reference_(std::move(reference_by_id)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", dir_, ec.message()));
}

namespace {

void header(fmt::ostream& f, std::size_t points, std::size_t cells) {
  f.print("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
          "<UnstructuredGrid>\n<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", points, cells);
}

void footer(fmt::ostream& f) { f.print("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"); }

void cells(fmt::ostream& f, const std::vector<std::vector<std::size_t>>& connectivity, int vtk_type) {
  f.print("<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (const auto& c : connectivity)
    for (std::size_t v : c) f.print("{} ", v);
  f.print("\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
  std::size_t offset = 0;
  for (const auto& c : connectivity) f.print("{} ", offset += c.size());
  f.print("\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < connectivity.size(); ++i) f.print("{} ", vtk_type);
  f.print("\n</DataArray>\n</Cells>\n");
}

void points(fmt::ostream& f, const std::vector<Vec3>& x) {
  f.print("<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (const Vec3& p : x) f.print("{:.9e} {:.9e} {:.9e}\n", p.x, p.y, p.z);
  f.print("</DataArray>\n</Points>\n");
}

void scalars(fmt::ostream& f, const char* name, const std::vector<double>& v) {
  f.print("<DataArray type=\"Float64\" Name=\"{}\" format=\"ascii\">\n", name);
  for (double x : v) f.print("{:.7e} ", x);
  f.print("\n</DataArray>\n");
}

void vectors(fmt::ostream& f, const char* name, const std::vector<Vec3>& v) {
  f.print("<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" format=\"ascii\">\n", name);
  for (const Vec3& x : v) f.print("{:.7e} {:.7e} {:.7e}\n", x.x, x.y, x.z);
  f.print("</DataArray>\n");
}

void pvd(const std::string& path, const std::string& prefix, const std::vector<std::pair<double, int>>& snapshots) {
  auto f = fmt::output_file(path);
  f.print("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
  for (const auto& [t, i] : snapshots)
    f.print("<DataSet timestep=\"{:.9e}\" file=\"{}_{:06d}.vtu\"/>\n", t, prefix, i);
  f.print("</Collection>\n</VTKFile>\n");
}

}  // namespace

void VtkSeries::write(const Simulation& sim) {
  const int index = static_cast<int>(snapshots_.size());
  const Particles& p = sim.particles;
  std::vector<double> contacts(p.size(), 0.0);
  std::vector<std::vector<std::size_t>> lines;
  std::vector<double> normal_force, tangential_force;
  const ContactView view(sim);
  view.for_each_pair([&](const PairContact& c) {
    ++contacts[c.i];
    ++contacts[c.j];
    lines.push_back({c.i, c.j});
    normal_force.push_back(c.normal_force);
    tangential_force.push_back(norm(c.shear_force));
  });
  view.for_each_wall_contact([&](const WallContact& c) { ++contacts[c.particle]; });
  {  // particles
    auto f = fmt::output_file(fmt::format("{}/particles_{:06d}.vtu", dir_, index));
    header(f, p.size(), p.size());
    points(f, p.position);
    std::vector<std::vector<std::size_t>> vertices(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) vertices[i] = {i};
    cells(f, vertices, 1);  // VTK_VERTEX
    std::vector<Vec3> displacement(p.size());
    std::vector<double> id(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      displacement[i] = p.id[i] < reference_.size() ? p.position[i] - reference_[p.id[i]] : Vec3{};
      id[i] = p.id[i];
    }
    f.print("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    scalars(f, "radius", p.radius);
    vectors(f, "velocity", p.velocity);
    vectors(f, "displacement", displacement);
    vectors(f, "angular_velocity", p.angular_velocity);
    scalars(f, "contacts", contacts);
    scalars(f, "id", id);
    f.print("</PointData>\n");
    footer(f);
  }
  {  // contact network: a line between the centres of each touching pair
    auto f = fmt::output_file(fmt::format("{}/contacts_{:06d}.vtu", dir_, index));
    header(f, p.size(), lines.size());
    points(f, p.position);
    cells(f, lines, 3);  // VTK_LINE
    f.print("<CellData Scalars=\"normal_force\">\n");
    scalars(f, "normal_force", normal_force);
    scalars(f, "tangential_force", tangential_force);
    f.print("</CellData>\n");
    footer(f);
  }
  {  // walls: planes as squares spanning the particles, cylinders as quad strips
    double extent = 0.0;
    for (const Vec3& x : p.position) extent = std::max(extent, std::max({std::abs(x.x), std::abs(x.y), std::abs(x.z)}));
    std::vector<Vec3> vertices;
    std::vector<std::vector<std::size_t>> faces;
    std::vector<double> wall_index, wall_force;
    for (std::size_t w = 0; w < sim.walls.size(); ++w) {
      const Wall& wall = sim.walls[w];
      if (wall.type == WallType::plane) {
        const Vec3 n = wall.normal;
        const Vec3 helper = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
        Vec3 u = cross(n, helper);
        u *= 1.0 / norm(u);
        const Vec3 v = cross(n, u);
        const double h = 1.2 * extent;
        const std::size_t base = vertices.size();
        for (auto [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) vertices.push_back(wall.point + (a * h) * u + (b * h) * v);
        faces.push_back({base, base + 1, base + 2, base + 3});
        wall_index.push_back(w);
        wall_force.push_back(wall.normal_force_sum);
      } else {
        const int segments = 48;
        const double z0 = std::isfinite(wall.z_min) ? wall.z_min : -extent, z1 = std::isfinite(wall.z_max) ? wall.z_max : extent;
        const std::size_t base = vertices.size();
        for (int s = 0; s < segments; ++s) {
          const double a = 2 * M_PI * s / segments;
          const double x = wall.axis_x + wall.radius * std::cos(a), y = wall.axis_y + wall.radius * std::sin(a);
          vertices.push_back({x, y, z0});
          vertices.push_back({x, y, z1});
        }
        for (int s = 0; s < segments; ++s) {
          const std::size_t a = base + 2 * s, b = base + 2 * ((s + 1) % segments);
          faces.push_back({a, b, b + 1, a + 1});
          wall_index.push_back(w);
          wall_force.push_back(wall.normal_force_sum);
        }
      }
    }
    auto f = fmt::output_file(fmt::format("{}/walls_{:06d}.vtu", dir_, index));
    header(f, vertices.size(), faces.size());
    points(f, vertices);
    cells(f, faces, 9);  // VTK_QUAD
    f.print("<CellData Scalars=\"wall\">\n");
    scalars(f, "wall", wall_index);
    scalars(f, "normal_force_sum", wall_force);
    f.print("</CellData>\n");
    footer(f);
  }
  snapshots_.push_back({sim.time, index});
  for (const char* prefix : {"particles", "contacts", "walls"})
    pvd(fmt::format("{}/{}.pvd", dir_, prefix), prefix, snapshots_);
}

}  // namespace grainlab
