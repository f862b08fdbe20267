#include <elastosph/base/huge_pages.h>

#include <cstdint>

#if defined(__linux__)
#  include <sys/mman.h>
#endif

namespace elastosph
{
  namespace
  {
    constexpr std::size_t huge_page_bytes = std::size_t(2) << 20;

    // Only the huge pages that lie wholly inside [begin, begin + bytes) can
    // be backed by one; the advice is a hint, so a failure changes nothing
    // but the page size.
    void
    advise_huge_pages(void *begin, std::size_t bytes)
    {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
      const std::uintptr_t first = reinterpret_cast<std::uintptr_t>(begin);
      const std::uintptr_t start =
        (first + huge_page_bytes - 1) / huge_page_bytes * huge_page_bytes;
      const std::uintptr_t end =
        (first + bytes) / huge_page_bytes * huge_page_bytes;
      if (end > start)
        madvise(reinterpret_cast<void *>(start), end - start, MADV_HUGEPAGE);
#else
      (void)begin;
      (void)bytes;
#endif
    }
  } // namespace

  void
  assign_on_huge_pages(std::vector<double> &v, std::size_t n, double value)
  {
    if (n * sizeof(double) < 4 * huge_page_bytes)
      {
        v.assign(n, value);
        return;
      }
    // reserve() allocates without writing, so the advice precedes the first
    // touch of every page; assign() then writes each once.
    std::vector<double> fresh;
    fresh.reserve(n);
    advise_huge_pages(fresh.data(), n * sizeof(double));
    fresh.assign(n, value);
    v.swap(fresh);
  }
} // namespace elastosph
