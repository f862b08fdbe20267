// elastosph-lamb: print an exact Lamb's-problem reference trace as CSV.
//
//   elastosph-lamb --dim 3 --lambda 1 --mu 1 --rho 1 --half-width 0.5
//                  --center 0,0 --amplitude 1 --time-function triangle
//                  --duration 2 --receiver 2,0 --t0 0 --t1 8 --n 801
//
// Output: header "t,uz,vz" (2D: "t,uy,vy") then one line per sample.

#include <elastosph/analytic/lamb_2d.h>
#include <elastosph/analytic/lamb_3d.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
  const char *usage_text =
    "usage: elastosph-lamb [options]\n"
    "  --dim 2|3               problem dimension (default 3)\n"
    "  --lambda L --mu M --rho R  material (default 1 1 1; 0 <= nu < 1/2)\n"
    "  --half-width l          half width of the loaded square/strip (0.5)\n"
    "  --point                 point (3D) or line (2D) load instead\n"
    "  --center cx[,cy]        load centre on the surface (0,0)\n"
    "  --amplitude A           pressure (or force) amplitude (1)\n"
    "  --time-function name    triangle | c6_bump (or 'c6 bump') | ricker\n"
    "                          (triangle)\n"
    "  --duration T            duration of the time function (2)\n"
    "  --receiver x[,y]        surface receiver (required)\n"
    "  --t0 a --t1 b --n N     N samples uniformly on [a, b] (0 8 801)\n"
    "  --help                  this text\n"
    "Prints CSV: t,uz,vz (vertical displacement and velocity, z up; in 2D\n"
    "t,uy,vy, y up).\n";

  double
  to_double(const std::string &name, const std::string &value)
  {
    std::size_t pos = 0;
    double      v   = 0.0;
    try
      {
        v = std::stod(value, &pos);
      }
    catch (const std::exception &)
      {
        pos = 0;
      }
    if (pos != value.size() || value.empty() || !std::isfinite(v))
      throw std::invalid_argument("option " + name + ": '" + value +
                                  "' is not a finite number");
    return v;
  }

  std::vector<double>
  to_list(const std::string &name, const std::string &value)
  {
    std::vector<double> out;
    std::stringstream   ss(value);
    std::string         item;
    while (std::getline(ss, item, ','))
      out.push_back(to_double(name, item));
    if (out.empty() || out.size() > 2)
      throw std::invalid_argument("option " + name +
                                  ": expected x or x,y, got '" + value + "'");
    return out;
  }
} // namespace

int
main(int argc, char **argv)
{
  using namespace elastosph::analytic;
  try
    {
      std::map<std::string, std::string> opt;
      bool                               point  = false;
      const std::vector<std::string>     valued = {"--dim",
                                                   "--lambda",
                                                   "--mu",
                                                   "--rho",
                                                   "--half-width",
                                                   "--center",
                                                   "--centre",
                                                   "--amplitude",
                                                   "--time-function",
                                                   "--duration",
                                                   "--receiver",
                                                   "--t0",
                                                   "--t1",
                                                   "--n"};
      for (int i = 1; i < argc; ++i)
        {
          const std::string a = argv[i];
          if (a == "--help" || a == "-h")
            {
              std::cout << usage_text;
              return 0;
            }
          if (a == "--point")
            {
              point = true;
              continue;
            }
          bool known = false;
          for (const auto &v : valued)
            known = known || (a == v);
          if (!known)
            throw std::invalid_argument("unknown option '" + a + "'");
          if (i + 1 >= argc)
            throw std::invalid_argument("option " + a + " needs a value");
          const std::string key = a == "--centre" ? "--center" : a;
          if (opt.count(key))
            throw std::invalid_argument(
              "option " + key + " given twice" +
              (key == "--receiver" ? " (one receiver per call: run it once "
                                     "per receiver)"
                                   : ""));
          opt[key] = argv[++i];
        }
      auto get = [&](const std::string &k, double def) {
        return opt.count(k) ? to_double(k, opt[k]) : def;
      };
      const double d = get("--dim", 3);
      if (d != 2 && d != 3)
        throw std::invalid_argument("option --dim: must be 2 or 3");
      const int dim = static_cast<int>(d);

      Material m;
      m.lambda = get("--lambda", 1.0);
      m.mu     = get("--mu", 1.0);
      m.rho    = get("--rho", 1.0);
      if (!(m.rho > 0))
        throw std::invalid_argument("option --rho: must be > 0");
      if (!(m.mu > 0))
        throw std::invalid_argument("option --mu: must be > 0");
      if (!(m.lambda >= 0))
        throw std::invalid_argument(
          "option --lambda: must be >= 0 (the references need Poisson's "
          "ratio in [0, 1/2))");

      SurfaceLoad load;
      load.half_width = point ? 0.0 : get("--half-width", 0.5);
      if (!point && !(load.half_width > 0.0))
        throw std::invalid_argument(
          "option --half-width: must be > 0 (use --point for a point load)");
      load.amplitude = get("--amplitude", 1.0);
      load.duration  = get("--duration", 2.0);
      if (opt.count("--time-function"))
        load.time_function = parse_time_function(opt["--time-function"]);
      if (opt.count("--center"))
        {
          const auto c = to_list("--center", opt["--center"]);
          if (dim == 2 && c.size() > 1 && c[1] != 0.0)
            throw std::invalid_argument(
              "option --center: in 2D give the surface coordinate x only");
          load.centre[0] = c[0];
          load.centre[1] = c.size() > 1 ? c[1] : 0.0;
        }
      if (!opt.count("--receiver"))
        throw std::invalid_argument("option --receiver is required");
      const auto rec = to_list("--receiver", opt["--receiver"]);
      if (dim == 2 && rec.size() != 1 && rec[1] != 0.0)
        throw std::invalid_argument(
          "option --receiver: in 2D give the surface coordinate x only");
      if (point &&
          std::hypot(rec[0] - load.centre[0],
                     (rec.size() > 1 ? rec[1] : 0.0) -
                       (dim == 3 ? load.centre[1] : 0.0)) <=
            1e-9 * (1 + std::abs(load.centre[0]) + std::abs(load.centre[1])))
        throw std::invalid_argument(
          "option --receiver: at the point (line) load, where the exact "
          "solution is singular; move it off the load or give the load a "
          "--half-width");

      const double t0 = get("--t0", 0.0), t1 = get("--t1", 8.0);
      const double nn = get("--n", 801);
      if (!(nn >= 1) || nn != static_cast<long>(nn) || nn > 1e7)
        throw std::invalid_argument("option --n: must be a positive integer");
      if (!(t1 >= t0))
        throw std::invalid_argument("options --t0/--t1: need t1 >= t0");
      const long          n = static_cast<long>(nn);
      std::vector<double> times(n);
      for (long i = 0; i < n; ++i)
        times[i] = (n == 1) ? t0 : t0 + (t1 - t0) * i / (n - 1);

      Trace tr;
      if (dim == 3)
        tr =
          Lamb3D(m, load).trace(rec[0], rec.size() > 1 ? rec[1] : 0.0, times);
      else
        tr = Lamb2D(m, load).trace(rec[0], times);

      std::ostringstream out;
      out << std::setprecision(12);
      // The vertical component: z in 3D, y in 2D (as the main program's
      // files name it).
      out << (dim == 3 ? "t,uz,vz\n" : "t,uy,vy\n");
      for (long i = 0; i < n; ++i)
        out << tr.time[i] << ',' << tr.displacement_z[i] << ','
            << tr.velocity_z[i] << '\n';
      std::cout << out.str();
      return 0;
    }
  catch (const std::exception &e)
    {
      std::cerr << "elastosph-lamb: error: " << e.what() << "\n"
                << "(run with --help for the options)\n";
      return 2;
    }
}
