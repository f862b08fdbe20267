// The roofline of this machine, measured in the benchmark binary itself
// (same compiler flags, -march=native, same OpenMP runtime): the STREAM
// triad bandwidth and an FMA peak, and the counters every operator
// benchmark reports against them. Header-only, shared by bench_sph.cc and
// bench_fem.cc.
//
//   attainable = min(peak_flops, intensity * triad_bandwidth),
//   intensity  = flops per update / bytes per update,
//   fraction   = achieved flop rate / attainable.
//
// Bytes are the compulsory traffic of the data structure (each array read
// or written once per application, no write-allocate, like STREAM's own
// count); the benchmark that sets them says how it counts.
#ifndef elastosph_tests_benchmarks_roofline_h
#define elastosph_tests_benchmarks_roofline_h

#include <benchmark/benchmark.h>
#include <omp.h>

#if defined(__AVX512F__)
#  include <immintrin.h>
#endif

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <map>
#include <vector>

namespace elastosph::bench
{
  using Clock = std::chrono::steady_clock;

  inline double
  seconds_since(const Clock::time_point start)
  {
    return std::chrono::duration<double>(Clock::now() - start).count();
  }

  /// Bytes/s of a[i] = b[i] + 3 c[i] on 3 x 128 MiB (far beyond the
  /// caches), 24 bytes per i (STREAM's count), best of @p repetitions.
  inline double
  triad_bandwidth(const int threads, const unsigned int repetitions = 10)
  {
    const std::size_t n = std::size_t(1) << 24;
    // First touch by the threads that use the pages.
    std::vector<double> a(n), b(n), c(n);
#pragma omp          parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < n; ++i)
      {
                 a[i] = 1.0;
                 b[i] = 2.0;
                 c[i] = 3.0;
      }
    double best = 1e300;
    for (unsigned int r = 0; r < repetitions; ++r)
      {
                 const auto start = Clock::now();
#pragma omp parallel for schedule(static) num_threads(threads)
        for (std::size_t i = 0; i < n; ++i)
          a[i] = b[i] + 3.0 * c[i];
        benchmark::DoNotOptimize(a.data());
        benchmark::ClobberMemory();
        best = std::min(best, seconds_since(start));
      }
    return 3.0 * sizeof(double) * n / best;
  }

  /// Flop/s of independent FMA chains, best of @p repetitions: 16 chains
  /// of 8-wide AVX-512 FMAs per thread (Zen 5: 2 FMA pipes x 4 cycles
  /// latency need 8 in flight), 2 flops per lane and FMA.
  inline double
  fma_peak(const int threads, const unsigned int repetitions = 5)
  {
             const long iterations          = 1L << 23;
             double     best                = 1e300;
             double     lanes_per_iteration = 0;
             for (unsigned int r = 0; r < repetitions; ++r)
      {
                 const auto start = Clock::now();
#pragma omp parallel num_threads(threads)
        {
         #if defined(__AVX512F__)
          constexpr int chains = 16, width = 8;
          __m512d       acc[chains];
          for (int j = 0; j < chains; ++j)
            acc[j] = _mm512_set1_pd(1.0 + 1e-3 * j + omp_get_thread_num());
          // x <- x * m + s with m just below 1: stays finite and normal.
          const __m512d m = _mm512_set1_pd(1.0 - 1e-12);
          const __m512d s = _mm512_set1_pd(1e-12);
          for (long i = 0; i < iterations; ++i)
            for (int j = 0; j < chains; ++j)
              acc[j] = _mm512_fmadd_pd(acc[j], m, s);
          __m512d sum = acc[0];
          for (int j = 1; j < chains; ++j)
            sum = _mm512_add_pd(sum, acc[j]);
          double lanes[width];
          _mm512_storeu_pd(lanes, sum);
          double out = 0;
          for (int k = 0; k < width; ++k)
            out += lanes[k];
#else
          // Portable fallback (GCC vector extension, 4 doubles).
          typedef double v4 __attribute__((vector_size(32)));
          constexpr int  chains = 12, width = 4;
          v4             acc[chains];
          for (int j = 0; j < chains; ++j)
            acc[j] = v4{} + (1.0 + 1e-3 * j + omp_get_thread_num());
          const v4 m = v4{} + (1.0 - 1e-12), s = v4{} + 1e-12;
          for (long i = 0; i < iterations; ++i)
            for (int j = 0; j < chains; ++j)
              acc[j] = acc[j] * m + s;
          double out = 0;
          for (int j = 0; j < chains; ++j)
            for (int k = 0; k < width; ++k)
              out += acc[j][k];
#endif
          benchmark::DoNotOptimize(out);
#pragma omp single
          lanes_per_iteration = double(chains) * width;
        }
        best = std::min(best, seconds_since(start));
      }
    return 2.0 * lanes_per_iteration * iterations * threads / best;
  }

  struct Roofline
  {
    int    threads;
    double bandwidth;  ///< bytes/s, STREAM triad
    double peak_flops; ///< flop/s, FMA chains
  };

  /// Measured once per thread count and process, on first use.
  inline const Roofline &
  roofline(const int threads)
  {
    static std::map<int, Roofline> cache;
    auto                           it = cache.find(threads);
    if (it == cache.end())
      it = cache
             .emplace(threads,
                      Roofline{threads,
                               triad_bandwidth(threads),
                               fma_peak(threads)})
             .first;
    return it->second;
  }

  /// All threads OpenMP uses (the SPH operator's parallel loops).
  inline int
  all_threads()
  {
    return omp_get_max_threads();
  }

  /**
   * Set the counters of an operator benchmark from the wall time of its
   * timed loop: updates/s, bytes and flops per update, achieved GB/s and
   * GFLOP/s, the roofline's attainable GFLOP/s for this intensity and the
   * fraction of it reached. @p threads picks the roofline (1 for the FEM,
   * which runs one MPI rank per core).
   */
  inline void
  set_roofline_counters(benchmark::State &state,
                        const double      seconds,
                        const double      updates_per_iteration,
                        const double      bytes_per_update,
                        const double      flops_per_update,
                        const int         threads)
  {
    const Roofline &roof      = roofline(threads);
    const double    updates   = updates_per_iteration * state.iterations();
    const double    rate      = updates / seconds;
    const double    gbs       = 1e-9 * rate * bytes_per_update;
    const double    gflops    = 1e-9 * rate * flops_per_update;
    const double    intensity = flops_per_update / bytes_per_update;
    const double    attainable =
      1e-9 * std::min(roof.peak_flops, intensity * roof.bandwidth);
    state.counters["Mupdates/s"]   = 1e-6 * rate;
    state.counters["B/update"]     = bytes_per_update;
    state.counters["flop/update"]  = flops_per_update;
    state.counters["GB/s"]         = gbs;
    state.counters["GFLOP/s"]      = gflops;
    state.counters["roof_GFLOP/s"] = attainable;
    state.counters["roof_frac"]    = gflops / attainable;
  }

  /// The roofline itself, as a benchmark row (so every output shows it).
  inline void
  roofline_benchmark(benchmark::State &state)
  {
    const int threads = state.range(0);
    for (auto _ : state)
      benchmark::DoNotOptimize(roofline(threads).bandwidth);
    const Roofline &roof           = roofline(threads);
    state.counters["threads"]      = threads;
    state.counters["triad_GB/s"]   = 1e-9 * roof.bandwidth;
    state.counters["peak_GFLOP/s"] = 1e-9 * roof.peak_flops;
    state.counters["ridge_flop/B"] = roof.peak_flops / roof.bandwidth;
  }
} // namespace elastosph::bench

#endif
