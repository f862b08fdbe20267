// SW4's surface measure (Receivers/Surface times): the samples of both
// methods agree with their own receiver traces, and errInf/solInf agrees
// with the same measure recomputed here from surface.csv and the exact
// solution.
#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/analysis/surface_error.h>
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/scene/scene.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace elastosph;

namespace
{
  std::vector<std::vector<double>>
  read_numbers(const std::string &file)
  {
    std::ifstream                    in(file);
    std::string                      line;
    std::vector<std::vector<double>> rows;
    std::getline(in, line); // header
    while (std::getline(in, line))
      {
        std::vector<double> row;
        std::stringstream   s(line);
        std::string         cell;
        while (std::getline(s, cell, ','))
          row.push_back(std::strtod(cell.c_str(), nullptr));
        rows.push_back(row);
      }
    return rows;
  }

  std::string
  scene_text(const std::string &dir)
  {
    std::ifstream in(std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d.prm");
    std::stringstream text;
    text << in.rdbuf()
         << "\nset Methods = sph, fem\n"
            "subsection FEM\n set Cell size = 0.5\n set Polynomial degree = "
            "2\nend\n"
            "subsection Surface load\n set Time function = c6 bump\nend\n"
            "subsection Time\n set End time = 2.5\nend\n"
            "subsection Receivers\n set Interval = 0.01\n"
            " set Surface times = 1.5, 2.5\nend\n"
            "subsection Output\n set Plot = false\n set Directory = "
         << dir << "\nend\n";
    return text.str();
  }
} // namespace

TEST(SurfaceError, MeasureOfKnownFields)
{
  // Samples equal to the exact field have no error; scaled by 1.1 the
  // measure is 0.1. The kept points are counted independently.
  const Scene scene =
    read_scene(std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d_point.prm",
               "subsection Receivers\n set Surface times = 2\nend\n");
  const analytic::Lamb3D exact(lamb_material(scene), lamb_load(scene));
  SurfaceSamples<3>      samples;
  samples.resolution = 0.5;
  samples.times      = {2.0};
  unsigned int kept  = 0;
  for (int i = 0; i <= 24; ++i)
    for (int j = 0; j <= 24; ++j)
      {
        const double x = 0.5 * i, y = 0.5 * j;
        samples.points.emplace_back(x, y, 0.0);
        const bool source = i == 12 && j == 12; // singular there
        samples.values.push_back(
          source ? 0.0 : 1.1 * exact.displacement_z(x, y, 2.0));
        const bool rim = i == 0 || j == 0 || i == 24 || j == 24;
        kept += !rim && std::hypot(x - 6, y - 6) >= 2.0;
      }
  const auto rows = surface_errors(scene, samples, "test");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].n_points, kept);
  EXPECT_NEAR(rows[0].relative, 0.1, 1e-12);
  EXPECT_GT(rows[0].sol_inf, 1e-3);

  // With a damping layer of width 1.5 the points within 1.5 of the
  // transmitting side faces (x or y < 1.5 or > 10.5) record damped motion
  // and are left out too.
  const Scene layered =
    read_scene(std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d_point.prm",
               "subsection Receivers\n set Surface times = 2\nend\n"
               "subsection Boundary conditions\n set Damping layer width = "
               "1.5\nend\n");
  unsigned int kept_outside = 0;
  for (const auto &p : samples.points)
    kept_outside += std::min({p[0], p[1], 12 - p[0], 12 - p[1]}) >= 1.5 &&
                    std::hypot(p[0] - 6, p[1] - 6) >= 2.0;
  const auto layer_rows = surface_errors(layered, samples, "test");
  ASSERT_EQ(layer_rows.size(), 1u);
  EXPECT_EQ(layer_rows[0].n_points, kept_outside);
  EXPECT_LT(kept_outside, kept);
}

TEST(SurfaceError, SamplesAgreeWithReceiversAndTheMeasure)
{
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("elastosph_surface_" + std::to_string(::getpid())))
                            .string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/scene.prm") << scene_text(dir);
  const std::string command = std::string(ELASTOSPH_BINARY) + " " + dir +
                              "/scene.prm > " + dir + "/log.txt 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const Scene            scene = read_scene(dir + "/scene.prm");
  const analytic::Lamb3D exact(lamb_material(scene), lamb_load(scene));

  // The receiver (2, 0, 0) is a FEM node and an SPH particle: its surface
  // sample at t = 1.5 is its trace at t = 1.5. Both methods record their
  // receivers at the first step at or after each sample time and take the
  // surface sample from the step before t = 1.5 (third-order Taylor), so
  // the sample and the trace interpolated linearly between the recorded
  // steps around t = 1.5 differ by less than one step's motion. The
  // interval (0.01) is below both steps, so every step is recorded; FEM's
  // v^n and a^n are the central differences of its u, so its sample is the
  // quadratic through the trace at the three steps around t = 1.5 (to
  // round-off).
  for (const std::string method : {"fem", "sph"})
    {
      const auto surface = read_numbers(dir + "/" + method + "/surface.csv");
      const auto traces  = read_numbers(dir + "/" + method + "/receivers.csv");
      double     sample = NAN, trace = NAN, peak = 0, t_before = -1,
             step_motion = 0, quadratic = NAN;
      for (const auto &r : surface)
        if (r[0] == 1.5 && std::abs(r[1] - 2) < 1e-9 && std::abs(r[2]) < 1e-9)
          sample = r[4];
      // receivers.csv: receiver,x,y,z,t,ux,uy,uz,...; linear in time.
      for (unsigned int k = 0; k + 1 < traces.size(); ++k)
        if (traces[k][0] == 1 && traces[k + 1][0] == 1)
          {
            peak = std::max(peak, std::abs(traces[k][7]));
            if (traces[k][4] <= 1.5 + 1e-12 && traces[k + 1][4] > 1.5 + 1e-12)
              {
                const double w =
                  (1.5 - traces[k][4]) / (traces[k + 1][4] - traces[k][4]);
                trace       = (1 - w) * traces[k][7] + w * traces[k + 1][7];
                t_before    = traces[k][4];
                step_motion = std::abs(traces[k + 1][7] - traces[k][7]);
                if (k > 0 && traces[k - 1][0] == 1)
                  {
                    const double t0 = traces[k - 1][4], t1 = traces[k][4],
                                 t2 = traces[k + 1][4], x = 1.5;
                    EXPECT_NEAR(t2 - t1, t1 - t0, 1e-12) << method;
                    quadratic = traces[k - 1][7] * (x - t1) * (x - t2) /
                                  ((t0 - t1) * (t0 - t2)) +
                                traces[k][7] * (x - t0) * (x - t2) /
                                  ((t1 - t0) * (t1 - t2)) +
                                traces[k + 1][7] * (x - t0) * (x - t1) /
                                  ((t2 - t0) * (t2 - t1));
                  }
              }
          }
      ASSERT_TRUE(std::isfinite(sample)) << method;
      ASSERT_GE(t_before, 0) << method;
      EXPECT_GT(step_motion, 0) << method;
      EXPECT_NEAR(sample, trace, step_motion) << method;
      if (method == "fem")
        {
          EXPECT_NEAR(sample, quadratic, 1e-9 * peak);
        }
    }

  // errInf / solInf recomputed from surface.csv and the exact solution.
  std::map<std::pair<std::string, double>, double> reported;
  std::ifstream csv(dir + "/surface_errors.csv");
  std::string   line;
  std::getline(csv, line);
  while (std::getline(csv, line))
    {
      std::stringstream s(line);
      std::string       method, t, n, e, u, rel;
      std::getline(s, method, ',');
      std::getline(s, t, ',');
      std::getline(s, n, ',');
      std::getline(s, e, ',');
      std::getline(s, u, ',');
      std::getline(s, rel, ',');
      reported[{method, std::stod(t)}] = std::stod(rel);
    }
  ASSERT_EQ(reported.size(), 4u);
  // The run's log prints each row with the exact field's size over the
  // method's points and the radius left out (4 resolutions + 0.5).
  {
    std::ifstream      log_file(dir + "/log.txt");
    std::ostringstream log;
    log << log_file.rdbuf();
    for (const std::string w :
         {" points beyond r = 2.5 of the load centre", // SPH, spacing 0.5
          " points beyond r = 1.5 of the load centre", // FEM Q2, cells 0.5
          "(max |exact| "})
      EXPECT_NE(log.str().find(w), std::string::npos) << w << "\n" << log.str();
  }
  for (const std::string method : {"fem", "sph"})
    {
      const double resolution = method == "fem" ? 0.25 : 0.5;
      for (const double t : {1.5, 2.5})
        {
          double err = 0, sol = 0;
          for (const auto &r :
               read_numbers(dir + "/" + method + "/surface.csv"))
            {
              if (r[0] != t || std::abs(std::abs(r[1]) - 3.5) < 1e-9 ||
                  std::abs(std::abs(r[2]) - 3.5) < 1e-9 ||
                  std::hypot(r[1], r[2]) < 4 * resolution + 0.5)
                continue;
              const double u = exact.displacement_z(r[1], r[2], t);
              err            = std::max(err, std::abs(r[4] - u));
              sol            = std::max(sol, std::abs(u));
            }
          const double reported_value = reported[{method, t}];
          EXPECT_NEAR(reported_value, err / sol, 1e-6 * err / sol)
            << method << " t = " << t;
          // Q2 with 0.25 node distance resolves the pulse once it is
          // away from the exclusion zone (measured 0.059 at t = 2.5); SPH
          // at spacing 0.5 does not (measured 1.8), so only FEM is bounded.
          if (method == "fem" && t == 2.5)
            {
              EXPECT_LT(err / sol, 0.1);
            }
          std::cout << "[measured] " << method << " t = " << t
                    << ": errInf/solInf " << err / sol << "\n";
        }
    }
}

// The exact half-space solution stands for a box run only when the box
// carries the load it assumes: the whole square on the top face.
TEST(LambReference, AppliesToAWholeSquareOnTheTopOnly)
{
  const auto scene_with = [](const std::string &load) {
    return read_scene_from_string("subsection Surface load\n" + load + "end\n",
                                  "lamb.prm");
  };
  std::string why;
  EXPECT_TRUE(is_lamb_problem(scene_with(""), &why)) << why;
  // 3.5 is the default box's half side: a square of half width 3.5 fills
  // the face, one of 3.6 (or of 1 about x = 3) reaches past it.
  EXPECT_TRUE(is_lamb_problem(scene_with(" set Half width = 3.5\n"), &why))
    << why;
  for (const std::string load :
       {" set Half width = 3.6\n",
        " set Center = 3, 0, 0\n set Half width = 1\n",
        " set Center = 0, -3, 0\n set Half width = 1\n"})
    {
      why.clear();
      EXPECT_FALSE(is_lamb_problem(scene_with(load), &why)) << load;
      EXPECT_EQ(why, "the loaded square reaches past the top face") << load;
    }
  // A point force has no extent.
  EXPECT_TRUE(is_lamb_problem(
    scene_with(" set Center = 3.5, 0, 0\n set Half width = 0\n"),
    &why))
    << why;
}

// The half-space solution is no receiver's reference below the surface, at
// the edge of the top face (where the window would close at the direct P
// arrival: errors of 10-40 were reported at (4, 0)) or in a damping layer:
// those receivers get NaN traces, so no error; the others the exact one.
TEST(LambReference, NoReferenceAtEdgesInTheLayerOrBelow)
{
  const Scene scene = read_scene_from_string(
    "set Dimension = 2\n"
    "subsection Geometry\n set Lower corner = -4, -8\n"
    " set Upper corner = 4, 0\nend\n"
    "subsection Surface load\n set Center = 0, 0\nend\n"
    "subsection Boundary conditions\n set Transmitting = 0, 1, 2\n"
    " set Damping layer width = 1\nend\n"
    "subsection Receivers\n set Points = 1, 0; 4, 0; 3.5, 0; 1, -1\nend\n",
    "gaps.prm");
  const auto gaps = exact_reference_gaps<2>(scene);
  ASSERT_EQ(gaps.size(), 4u);
  EXPECT_EQ(gaps[0], "");
  EXPECT_EQ(gaps[1],
            "on the edge of the top face, where another face meets it");
  EXPECT_EQ(gaps[2], "in the damping layer, which damps its motion");
  EXPECT_EQ(gaps[3], "not on the free surface");
  const std::vector<double> times = {0.5, 1.0, 1.5};
  const auto                ref   = lamb_reference<2>(scene, times);
  for (unsigned int r = 0; r < 4; ++r)
    for (unsigned int k = 0; k < times.size(); ++k)
      EXPECT_EQ(std::isnan(ref.velocity(r, k)[1]), r > 0) << r << " " << k;
  // The exact trace at (1, 0) moves by t = 1.5 (c_p t > 1).
  EXPECT_NE(ref.velocity(0, 2)[1], 0.0);
}
