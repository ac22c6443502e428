// Simulation.contacts() and Simulation.wall_contacts(): the contact view's touching contacts as
// NumPy arrays (copies), one column a quantity (docs/python.md).
#include <vector>

#include "engine/contact_view.hpp"
#include "engine/simulation.hpp"
#include "python/bindings.hpp"

namespace grainlab::python {

// The touching particle pairs of the contact view as arrays (copies), particle ids for i and j.
py::dict contact_arrays(const Simulation& sim) {
  std::vector<std::uint32_t> i, j, index_i, index_j;
  std::vector<Vec3> branch, normal, force, tangential;
  std::vector<double> overlap, normal_force, stiffness;
  const auto& id = sim.particles.id;
  ContactView(sim).for_each_pair([&](const PairContact& c) {
    i.push_back(id[c.i]), j.push_back(id[c.j]), index_i.push_back(c.i), index_j.push_back(c.j);
    branch.push_back(c.branch), normal.push_back(c.normal()), force.push_back(c.force_on_j);
    tangential.push_back(c.tangential_force());
    overlap.push_back(c.overlap), normal_force.push_back(c.normal_force), stiffness.push_back(c.normal_stiffness);
  });
  py::dict d;
  d["i"] = py::array_t<std::uint32_t>(i.size(), i.data());
  d["j"] = py::array_t<std::uint32_t>(j.size(), j.data());
  d["index_i"] = py::array_t<std::uint32_t>(index_i.size(), index_i.data());
  d["index_j"] = py::array_t<std::uint32_t>(index_j.size(), index_j.data());
  d["branch"] = vec3_copy(branch);
  d["normal"] = vec3_copy(normal);
  d["force_on_j"] = vec3_copy(force);
  d["tangential_force"] = vec3_copy(tangential);
  d["overlap"] = py::array_t<double>(overlap.size(), overlap.data());
  d["normal_force"] = py::array_t<double>(normal_force.size(), normal_force.data());
  d["normal_stiffness"] = py::array_t<double>(stiffness.size(), stiffness.data());
  return d;
}

py::dict wall_contact_arrays(const Simulation& sim) {
  std::vector<std::uint32_t> particle, index, wall;
  std::vector<Vec3> point, normal, force;
  std::vector<double> overlap, normal_force;
  ContactView(sim).for_each_wall_contact([&](const WallContact& c) {
    particle.push_back(sim.particles.id[c.particle]), index.push_back(c.particle), wall.push_back(c.wall);
    point.push_back(c.point), normal.push_back(c.normal), force.push_back(c.force_on_particle);
    overlap.push_back(c.overlap), normal_force.push_back(c.normal_force);
  });
  py::dict d;
  d["particle"] = py::array_t<std::uint32_t>(particle.size(), particle.data());
  d["index"] = py::array_t<std::uint32_t>(index.size(), index.data());
  d["wall"] = py::array_t<std::uint32_t>(wall.size(), wall.data());
  d["point"] = vec3_copy(point);
  d["normal"] = vec3_copy(normal);
  d["force_on_particle"] = vec3_copy(force);
  d["overlap"] = py::array_t<double>(overlap.size(), overlap.data());
  d["normal_force"] = py::array_t<double>(normal_force.size(), normal_force.data());
  return d;
}

}  // namespace grainlab::python
