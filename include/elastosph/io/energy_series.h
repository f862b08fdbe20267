#ifndef elastosph_io_energy_series_h
#define elastosph_io_energy_series_h

#include <string>
#include <vector>

namespace elastosph
{
  /**
   * The energy history of a run, written as `energy.csv` with the columns
   * `step,t,kinetic,strain,load_work,absorbed,total`:
   * - kinetic: 1/2 v^T M v; both solvers write 1/2 v^{n+1/2} M v^{n-1/2},
   *   equal to 1/2 |v^n|_M^2 up to O(dt^2), with which the discrete balance
   *   below holds exactly (doc/fem.md, doc/theory.md section 6),
   * - strain: 1/2 u^T K u (SPH's fourth-order integrator: of its modified
   *   operator),
   * - load_work: work done on the body by the loads since t = 0 (including
   *   the reactions of prescribed displacements, when a solver tracks them),
   * - absorbed: energy taken out by the transmitting (dashpot) boundaries
   *   since t = 0 (>= 0),
   * - total: kinetic + strain, the mechanical energy in the body.
   *
   * Energy conservation reads total - load_work + absorbed = constant (the
   * initial energy). Shared by the SPH and FEM solvers.
   */
  class EnergySeries
  {
  public:
    /// One row of energy.csv.
    struct Row
    {
      unsigned long step      = 0;
      double        time      = 0;
      double        kinetic   = 0;
      double        strain    = 0;
      double        load_work = 0;
      double        absorbed  = 0;

      /// kinetic + strain.
      double
      total() const
      {
        return kinetic + strain;
      }

      /// total - load_work + absorbed: constant when energy is conserved.
      double
      balance() const
      {
        return total() - load_work + absorbed;
      }
    };

    /// Append a row.
    void
    add(const Row &row)
    {
      data.push_back(row);
    }

    /// The rows so far.
    const std::vector<Row> &
    rows() const
    {
      return data;
    }

    /// Write `energy.csv` to @p path, full precision.
    void
    write_csv(const std::string &path) const;

    /// Read an `energy.csv` written by write_csv() (the total column is
    /// kinetic + strain and not stored separately).
    static EnergySeries
    read_csv(const std::string &path);

  private:
    std::vector<Row> data;
  };
} // namespace elastosph

#endif
