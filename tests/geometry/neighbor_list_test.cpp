// The neighbour search lists exactly the pairs that a test of all pairs finds, in the canonical
// order (rows by first member, partners ascending), for any thread count: in open space, in a
// periodic cell with three or more grid cells per axis (the half stencil wraps) and in one with
// fewer (a cell is its own neighbour twice), for a polydisperse cloud with a grading as wide
// as the default one (d_max / d_min = 3.75).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "geometry/neighbor_list.hpp"

using namespace grainlab;

namespace {

struct Cloud {
  std::vector<Vec3> position;
  std::vector<double> radius;
};

// n spheres of radii 40-150 um at random in the box [0, edge)^3 (overlaps allowed: the search
// does not care).
Cloud random_cloud(std::size_t n, double edge, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Cloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.position.push_back({edge * unit(rng), edge * unit(rng), edge * unit(rng)});
    c.radius.push_back(40e-6 + 110e-6 * unit(rng) * unit(rng));
  }
  return c;
}

// Every pair i < j with |x_j - x_i|^2 < (R_i + R_j + skin)^2 (minimum image in `box`), in the
// canonical order: the list a correct search must produce.
std::vector<std::pair<std::uint32_t, std::uint32_t>> all_pairs_within(const Cloud& c, double skin,
                                                                      const std::optional<PeriodicBox>& box) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 0; i < c.position.size(); ++i)
    for (std::uint32_t j = i + 1; j < c.position.size(); ++j) {
      Vec3 d = c.position[j] - c.position[i];
      if (box) d = box->minimum_image(d);
      const double cutoff = c.radius[i] + c.radius[j] + skin;
      if (norm2(d) < cutoff * cutoff) pairs.emplace_back(i, j);
    }
  return pairs;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> listed_pairs(const NeighborList& list) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) pairs.emplace_back(i, list.partner[k]);
  return pairs;
}

void expect_exact_list(const Cloud& c, double skin, const std::optional<PeriodicBox>& box) {
  const auto expected = all_pairs_within(c, skin, box);
  ASSERT_GT(expected.size(), c.position.size());  // a dense enough cloud to test anything
  for (const int threads : {1, 2, 3}) {
    NeighborList list;
    list.build(c.position, c.radius, skin, box, threads);
    const auto listed = listed_pairs(list);
    EXPECT_EQ(listed, expected) << "threads " << threads;
    ASSERT_EQ(list.first.size(), listed.size());
    for (std::size_t k = 0; k < listed.size(); ++k) ASSERT_EQ(list.first[k], listed[k].first) << "pair " << k;
  }
}

PeriodicBox periodic_cube(double edge) {
  PeriodicBox box;
  box.lo = {0, 0, 0};
  box.hi = {edge, edge, edge};
  box.periodic[0] = box.periodic[1] = box.periodic[2] = true;
  return box;
}

}  // namespace

TEST(NeighborList, OpenSpaceListsExactlyThePairsWithinTheCutoff) {
  // 5,000 spheres: above the parallel threshold, 9 grid cells per axis.
  expect_exact_list(random_cloud(5000, 3.0e-3, 1), 8e-6, std::nullopt);
}

TEST(NeighborList, PeriodicCellWrapsTheHalfStencil) {
  // 7 cells per axis: pairs across every face, edge and corner of the cell.
  expect_exact_list(random_cloud(3000, 2.4e-3, 2), 8e-6, periodic_cube(2.4e-3));
}

TEST(NeighborList, PeriodicCellWithTwoGridCellsPerAxis) {
  // Edge 0.7 mm: two grid cells per axis, each reached twice from its neighbour.
  expect_exact_list(random_cloud(300, 0.7e-3, 3), 8e-6, periodic_cube(0.7e-3));
}

TEST(NeighborList, MixedPeriodicAndOpenAxes) {
  PeriodicBox box = periodic_cube(2.0e-3);
  box.periodic[2] = false;  // z open: the cloud's own extent
  expect_exact_list(random_cloud(2500, 2.0e-3, 4), 8e-6, box);
}
