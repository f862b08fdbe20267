#ifndef elastosph_io_receiver_series_h
#define elastosph_io_receiver_series_h

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <string>
#include <vector>

namespace elastosph
{
  /**
   * Time series recorded at receivers: the positions (as written in the
   * scene), the sample times and, per receiver and time, the displacement
   * and velocity (dim components each). Shared by the SPH and FEM solvers
   * so that both write the same files.
   *
   * Files:
   * - CSV: header `receiver,x,y,z,t,ux,uy,uz,vx,vy,vz` (2D:
   *   `receiver,x,y,t,ux,uy,vx,vy`), one row per receiver and time, the
   *   receivers one after the other, full precision (17 significant
   *   digits, so a read gives back the same doubles).
   * - HDF5: datasets `positions` [receivers x dim], `time` [times],
   *   `displacement` and `velocity` [receivers x times x dim]; with a second
   *   series (SPH's raw values next to the sharpened ones) also a group
   *   `raw` holding its `displacement` and `velocity`; attributes
   *   `dimension`, `receivers` (their number: without receivers only `time`
   *   is written, HDF5's wrappers write no empty dataset) and `layout`.
   */
  template <int dim>
  class ReceiverSeries
  {
  public:
    /// No receivers.
    ReceiverSeries() = default;

    /// Receivers at @p positions, no samples yet.
    explicit ReceiverSeries(std::vector<dealii::Point<dim>> positions);

    /// Number of receivers.
    unsigned int
    n_receivers() const
    {
      return points.size();
    }

    /// Number of samples (times).
    unsigned int
    n_times() const
    {
      return sample_times.size();
    }

    /// The receiver positions.
    const std::vector<dealii::Point<dim>> &
    positions() const
    {
      return points;
    }

    /// The sample times.
    const std::vector<double> &
    times() const
    {
      return sample_times;
    }

    /**
     * Append the sample at time @p t: @p displacements and @p velocities
     * hold one vector per receiver. Times must increase.
     */
    void
    add_sample(double                                     t,
               const std::vector<dealii::Tensor<1, dim>> &displacements,
               const std::vector<dealii::Tensor<1, dim>> &velocities);

    /// Displacement at receiver @p r and sample @p k.
    const dealii::Tensor<1, dim> &
    displacement(unsigned int r, unsigned int k) const;

    /// Velocity at receiver @p r and sample @p k.
    const dealii::Tensor<1, dim> &
    velocity(unsigned int r, unsigned int k) const;

    /// Component @p c of the displacement at receiver @p r, all times.
    std::vector<double>
    displacement_trace(unsigned int r, unsigned int c) const;

    /// Component @p c of the velocity at receiver @p r, all times.
    std::vector<double>
    velocity_trace(unsigned int r, unsigned int c) const;

    /// Write the CSV file @p path (see the class documentation).
    void
    write_csv(const std::string &path) const;

    /**
     * Write the HDF5 file @p path (serial HDF5: call it on one MPI rank).
     * With @p raw (same receivers and times) its values go into the group
     * `raw`.
     */
    void
    write_hdf5(const std::string    &path,
               const ReceiverSeries *raw = nullptr) const;

    /// Read a file written by write_csv(); throws std::runtime_error.
    static ReceiverSeries
    read_csv(const std::string &path);

  private:
    std::vector<dealii::Point<dim>> points;
    std::vector<double>             sample_times;
    /// [time][receiver], row-major.
    std::vector<dealii::Tensor<1, dim>> u;
    std::vector<dealii::Tensor<1, dim>> v;
  };
} // namespace elastosph

#endif
