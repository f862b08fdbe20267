// Particle generation on the paper's box and on a Gmsh mesh; neighbour
// search against brute force.
#include <elastosph/base/exceptions.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/neighbor_list.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <random>

using namespace elastosph;

namespace
{
  Scene
  paper_scene(const std::string &extra = "")
  {
    std::ifstream in(std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d.prm");
    std::ostringstream text;
    text << in.rdbuf() << "\nsubsection SPH\n set Scheme = paper\nend\n"
         << extra;
    return read_scene_from_string(text.str(), "lamb_3d.prm");
  }
} // namespace

TEST(Particles, PaperBoxLattice)
{
  const Scene     scene = paper_scene();
  const Domain<3> domain(scene);
  const auto      particles = generate_particles(scene, domain);
  EXPECT_EQ(particles.n_real(), 15u * 15u * 15u);
  // Two virtual layers: the 19^3 extended lattice minus the box.
  EXPECT_EQ(particles.n_virtual(), 19u * 19u * 19u - 15u * 15u * 15u);

  // 225 particles on each face (edges and corners count for each face).
  const auto counts = particles.count_per_boundary_id();
  ASSERT_EQ(counts.size(), 6u);
  for (const auto &c : counts)
    EXPECT_EQ(c.second, 225u) << "id " << c.first;

  // Lumped volumes sum to the box volume, face areas to 49 each.
  double volume = 0;
  for (const double v : particles.lumped_volume)
    volume += v;
  EXPECT_NEAR(volume, 7.0 * 7.0 * 7.0, 1e-10);
  for (const auto &a : particles.area_per_boundary_id())
    EXPECT_NEAR(a.second, 49.0, 1e-10) << "id " << a.first;

  // Normals: face centre (0, 0, 0) on id 5 points +z; the corner
  // (-3.5, -3.5, -7) has the normalised diagonal and patches on 0, 2, 4.
  unsigned int top = 0, corner = 0;
  for (unsigned int a = 0; a < particles.n_real(); ++a)
    {
      const auto &x = particles.position[a];
      if (x.norm() < 1e-12)
        top = a;
      if ((x - dealii::Point<3>(-3.5, -3.5, -7)).norm() < 1e-12)
        corner = a;
    }
  EXPECT_NEAR(particles.normal(top)[2], 1.0, 1e-14);
  EXPECT_NEAR(particles.vector_area(top).norm(), 0.25, 1e-14);
  const auto n = particles.normal(corner);
  for (unsigned int d = 0; d < 3; ++d)
    EXPECT_NEAR(n[d], -1 / std::sqrt(3.0), 1e-14);
  ASSERT_EQ(particles.patch_start[corner + 1] - particles.patch_start[corner],
            3u);
  EXPECT_EQ(particles.patches[particles.patch_start[corner]].boundary_id, 0u);
  EXPECT_NEAR(particles.lumped_volume[corner], 0.25 * 0.25 * 0.25, 1e-15);

  // Virtual particles lie outside, within two spacings of the box.
  for (unsigned int a = particles.n_real(); a < particles.size(); ++a)
    {
      EXPECT_FALSE(domain.contains(particles.position[a], 1e-9));
      for (unsigned int d = 0; d < 3; ++d)
        EXPECT_LE(particles.position[a][d], domain.upper()[d] + 1.0 + 1e-12);
    }
}

TEST(Particles, VolumeAndAreaFractionsOnTheBox)
{
  const Scene     scene = paper_scene();
  const Domain<3> domain(scene);
  // Face, edge, corner: 1/2, 1/4, 1/8 (symmetric quadrature, exact).
  EXPECT_NEAR(domain.volume_fraction({0, 0, 0}, 1.0), 0.5, 1e-14);
  EXPECT_NEAR(domain.volume_fraction({3.5, 0, -3}, 1.0), 0.5, 1e-14);
  EXPECT_NEAR(domain.volume_fraction({3.5, 0, 0}, 1.0), 0.25, 1e-14);
  EXPECT_NEAR(domain.volume_fraction({3.5, 3.5, -3}, 1.0), 0.25, 1e-14);
  EXPECT_NEAR(domain.volume_fraction({3.5, 3.5, 0}, 1.0), 0.125, 1e-14);
  EXPECT_NEAR(domain.volume_fraction({0, 0, -3}, 1.0), 1.0, 1e-14);
  // A ball of radius 1 one half-radius below the face: the cap of height
  // 1/2 is outside: volume fraction 1 - (pi h^2 (3 - h) / 3) / (4 pi / 3).
  const double cap = M_PI * 0.25 * 2.5 / 3 / (4 * M_PI / 3);
  EXPECT_NEAR(domain.volume_fraction({0, 0, -0.5}, 1.0), 1 - cap, 2e-3);
  // Area fractions in the face plane: interior 1, edge 1/2, corner 1/4.
  const dealii::Tensor<1, 3> ez({0, 0, 1});
  EXPECT_NEAR(domain.area_fraction({0, 0, 0}, ez, 1.0), 1.0, 1e-14);
  EXPECT_NEAR(domain.area_fraction({3.5, 0, 0}, ez, 1.0), 0.5, 1e-14);
  EXPECT_NEAR(domain.area_fraction({3.5, 3.5, 0}, ez, 1.0), 0.25, 1e-14);
}

TEST(Particles, SpacingMustDivideTheBox)
{
  const Scene scene =
    paper_scene("subsection SPH\n set Particle spacing = 0.3\nend\n");
  const Domain<3> domain(scene);
  try
    {
      generate_particles(scene, domain);
      FAIL() << "no error for a spacing that does not divide the box";
    }
  catch (const InputError &e)
    {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("Particle spacing"), std::string::npos) << msg;
      EXPECT_NE(msg.find("0.3"), std::string::npos) << msg;
      EXPECT_NE(msg.find("lamb_3d.prm:"), std::string::npos) << msg;
    }
}

TEST(Particles, JitterMovesOnlyInteriorParticlesWithinTheBound)
{
  // Geometry / Particle jitter = 0.3: every coordinate of a particle off
  // the boundary moves by a uniform amount in [-0.3, 0.3] s; boundary and
  // virtual particles and the lumped volumes stay the lattice's; the same
  // seed gives the same particles.
  const auto jittered = [](const std::string &seed) {
    const Scene scene =
      paper_scene("subsection Geometry\n set Particle jitter = 0.3\n"
                  " set Jitter seed = " +
                  seed + "\nend\n");
    return generate_particles(scene, Domain<3>(scene));
  };
  const Scene  plain_scene = paper_scene();
  const auto   plain = generate_particles(plain_scene, Domain<3>(plain_scene));
  const auto   a7    = jittered("7");
  const auto   b7    = jittered("7");
  const auto   a8    = jittered("8");
  const double s     = plain.spacing;
  ASSERT_EQ(a7.size(), plain.size());
  ASSERT_EQ(a7.n_real(), plain.n_real());
  double       largest = 0, sum = 0, sum_sq = 0, seed_change = 0;
  unsigned int interior = 0, boundary = 0;
  for (unsigned int a = 0; a < plain.size(); ++a)
    {
      EXPECT_EQ(a7.position[a], b7.position[a]) << "particle " << a;
      const auto dx = a7.position[a] - plain.position[a];
      if (a >= plain.n_real() || plain.on_boundary(a))
        {
          // Exactly where they were (the faces stay faces).
          EXPECT_EQ(dx.norm(), 0.0) << "particle " << a;
          boundary += a < plain.n_real();
          continue;
        }
      ++interior;
      seed_change =
        std::max(seed_change, (a8.position[a] - a7.position[a]).norm());
      for (unsigned int d = 0; d < 3; ++d)
        {
          largest = std::max(largest, std::abs(dx[d]));
          sum += dx[d];
          sum_sq += dx[d] * dx[d];
        }
    }
  for (unsigned int a = 0; a < plain.n_real(); ++a)
    EXPECT_EQ(a7.lumped_volume[a], plain.lumped_volume[a]);
  EXPECT_EQ(interior, 13u * 13u * 13u);
  EXPECT_EQ(boundary, 15u * 15u * 15u - 13u * 13u * 13u);
  const double n = 3.0 * interior;
  std::cout << "[measured] jitter 0.3, seed 7: largest |dx_d| / s "
            << largest / s << ", mean dx_d / s " << sum / n / s
            << ", rms dx_d / s " << std::sqrt(sum_sq / n) / s
            << " (uniform: 0.3 / sqrt(3) = 0.1732); seed 8 moves particles by "
               "up to "
            << seed_change / s << " s\n";
  // The bound, and nearly reached (6591 draws: P(all < 0.29) ~ 1e-97).
  EXPECT_LE(largest, 0.3 * s * (1 + 1e-12));
  EXPECT_GT(largest, 0.29 * s);
  // Uniform statistics: mean 0 (sigma 0.0021 s), rms 0.3 / sqrt(3) s
  // (sigma 1.1 %); tolerances about 5 sigma.
  EXPECT_LT(std::abs(sum / n), 0.01 * s);
  EXPECT_NEAR(std::sqrt(sum_sq / n),
              0.3 / std::sqrt(3.0) * s,
              0.05 * 0.1732 * s);
  EXPECT_GT(seed_change, 0.1 * s);
}

TEST(Particles, JitterOutOfRangeIsRefused)
{
  for (const char *value : {"0.5", "-0.1", "abc"})
    {
      try
        {
          paper_scene(std::string("subsection Geometry\n set Particle jitter "
                                  "= ") +
                      value + "\nend\n");
          FAIL() << "no error for Particle jitter = " << value;
        }
      catch (const InputError &e)
        {
          const std::string msg = e.what();
          EXPECT_NE(msg.find("Particle jitter"), std::string::npos) << msg;
          EXPECT_NE(msg.find(value), std::string::npos) << msg;
          EXPECT_NE(msg.find("[0, 0.45]"), std::string::npos) << msg;
        }
    }
}

TEST(Particles, GmshMeshVertices)
{
  // tests/data/small_box.msh: a 2 x 1 x 1 box, physical surfaces 1..6.
  const Scene scene = read_scene_from_string(
    "subsection Geometry\n set Shape = gmsh\n set Mesh file = "
    "small_box.msh\nend\n"
    "subsection SPH\n set Scheme = paper\n set Particle spacing = 0.5\n"
    " set Virtual layers = 1\nend\n"
    "subsection Surface load\n set Boundary id = -1\nend\n"
    "subsection Receivers\n set Points = 1, 0.5, 0.5\nend\n",
    std::string(ELASTOSPH_TEST_DATA) + "/scene.prm");
  const Domain<3> domain(scene);
  EXPECT_FALSE(domain.is_box());
  ASSERT_EQ(domain.boundary_areas().size(), 6u);
  double total = 0;
  for (const auto &a : domain.boundary_areas())
    {
      EXPECT_GE(a.first, 1u);
      EXPECT_LE(a.first, 6u);
      total += a.second;
    }
  EXPECT_NEAR(total, 10.0, 1e-12);
  EXPECT_TRUE(domain.contains({1.0, 0.5, 0.5}));
  EXPECT_FALSE(domain.contains({2.1, 0.5, 0.5}));

  // Refined to edges of 0.5: a 5 x 3 x 3 vertex lattice.
  const auto particles = generate_particles(scene, domain);
  EXPECT_EQ(particles.n_real(), 45u);
  double volume = 0;
  for (const double v : particles.lumped_volume)
    volume += v;
  EXPECT_NEAR(volume, 2.0, 1e-12);
  double area = 0;
  for (const auto &a : particles.area_per_boundary_id())
    area += a.second;
  EXPECT_NEAR(area, 10.0, 1e-12);
  // Every vertex but the single interior line of 3 lies on the boundary;
  // each boundary vertex gets one virtual particle.
  unsigned int on_boundary = 0;
  for (unsigned int a = 0; a < particles.n_real(); ++a)
    on_boundary += particles.on_boundary(a);
  EXPECT_EQ(on_boundary, 45u - 3u);
  EXPECT_EQ(particles.n_virtual(), on_boundary);
}

TEST(Particles, NeighbourListMatchesBruteForce)
{
  std::mt19937                           rng(42);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  std::vector<dealii::Point<3>>          points(2000);
  for (auto &p : points)
    p = dealii::Point<3>(u(rng), u(rng), 0.3 * u(rng));
  NeighborList list;
  const double radius = 0.37;
  list.build(points, 1500, radius);
  ASSERT_EQ(list.n_queries(), 1500u);
  for (unsigned int a = 0; a < 1500; ++a)
    {
      std::vector<unsigned int> expected;
      for (unsigned int b = 0; b < points.size(); ++b)
        if (points[a].distance(points[b]) < radius)
          expected.push_back(b);
      ASSERT_EQ(list.n_neighbors(a), expected.size()) << a;
      for (unsigned int k = 0; k < expected.size(); ++k)
        EXPECT_EQ(list.index[list.start[a] + k], expected[k]);
    }
}
