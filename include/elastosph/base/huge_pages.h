#ifndef elastosph_base_huge_pages_h
#define elastosph_base_huge_pages_h

#include <cstddef>
#include <vector>

namespace elastosph
{
  /**
   * Make @p v hold @p n copies of @p value in fresh storage for which the
   * kernel has been asked for transparent huge pages (madvise
   * MADV_HUGEPAGE) before the first write. The state and scratch vectors of
   * a run are tens to hundreds of MB: with 4 KiB pages their first touch is
   * one page fault per 4 KiB, a visible part of the set-up, and the streaming
   * passes of a step walk through many more TLB entries. Where the kernel
   * gives no huge pages (THP "never", another system) this is an ordinary
   * assign. Vectors of less than a few huge pages are left alone.
   */
  void
  assign_on_huge_pages(std::vector<double> &v,
                       std::size_t          n,
                       double               value = 0.0);
} // namespace elastosph

#endif
