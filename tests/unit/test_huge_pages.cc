// assign_on_huge_pages: contents like assign(), and the kernel's advice
// in place on the storage where the system offers transparent huge pages.
#include <elastosph/base/huge_pages.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

namespace
{
  // The THPeligible flag of the mapping holding @p address, -1 if
  // /proc/self/smaps does not say (not Linux, an old kernel).
  int
  huge_page_eligible(const void *address)
  {
    std::ifstream        smaps("/proc/self/smaps");
    const std::uintptr_t x = reinterpret_cast<std::uintptr_t>(address);
    std::string          line;
    bool                 inside = false;
    while (std::getline(smaps, line))
      {
        std::uintptr_t     begin = 0, end = 0;
        char               dash = 0;
        std::istringstream head(line);
        if (head >> std::hex >> begin >> dash >> end && dash == '-')
          inside = begin <= x && x < end;
        else if (inside && line.rfind("THPeligible:", 0) == 0)
          return std::stoi(line.substr(12));
      }
    return -1;
  }

  std::string
  huge_page_mode()
  {
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string   text;
    std::getline(mode, text);
    return text;
  }

  void *
  aligned_interior(const void *p)
  {
    const std::uintptr_t huge = std::uintptr_t(2) << 20;
    return reinterpret_cast<void *>(
      (reinterpret_cast<std::uintptr_t>(p) + huge - 1) & ~(huge - 1));
  }
} // namespace

TEST(HugePages, AssignsLikeAssign)
{
  for (const std::size_t n :
       {std::size_t(0), std::size_t(7), std::size_t(3) << 20})
    {
      std::vector<double> v(n / 2 + 5, -1.0);
      elastosph::assign_on_huge_pages(v, n, 2.5);
      ASSERT_EQ(v.size(), n);
      for (std::size_t i = 0; i < n; i += 4099)
        {
          ASSERT_EQ(v[i], 2.5) << "at " << i << " of " << n;
        }
      if (n > 0)
        {
          EXPECT_EQ(v.back(), 2.5);
        }
    }
}

TEST(HugePages, LargeStorageIsAdvised)
{
  const std::string mode = huge_page_mode();
  if (mode.empty() || mode.find("[never]") != std::string::npos)
    GTEST_SKIP() << "transparent huge pages disabled on this system";
  if (mode.find("[madvise]") == std::string::npos)
    GTEST_SKIP() << "THP mode " << mode
                 << ": every large mapping is eligible, the advice cannot be "
                    "told apart";
  // 24 MiB: its 2 MiB-aligned interior is what the advice covers. (An
  // ordinary vector is not eligible in "madvise" mode unless it reuses heap
  // memory advised before: the advice stays with the heap's pages, so the
  // check discriminates in a fresh process only, as ctest runs each test.)
  std::vector<double> v;
  elastosph::assign_on_huge_pages(v, std::size_t(3) << 20);
  const int eligible = huge_page_eligible(aligned_interior(v.data()));
  if (eligible < 0)
    GTEST_SKIP() << "/proc/self/smaps has no THPeligible field";
  EXPECT_EQ(eligible, 1);
}
