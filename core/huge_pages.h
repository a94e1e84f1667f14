// Large buffers on transparent huge pages. Where a first touch of memory is expensive (a page
// fault per 4 KiB; on this project's virtual machines ~8 µs each, so ~0.2 s for 96 MB), asking
// the kernel for 2 MiB pages makes it one fault per 2 MiB. Only advice: where the kernel has no
// transparent huge pages (or only `never`), nothing changes.
#pragma once

#include <cstddef>
#include <vector>

namespace camsim {

/// Below this a buffer is left as it is (huge pages would round it up for little gain).
inline constexpr size_t kHugePageMinBytes = size_t{4} << 20;

/// madvise(MADV_HUGEPAGE) on the 2 MiB-aligned interior of [p, p + bytes), not yet touched.
void adviseHugePages(void* p, size_t bytes);

/// v.assign(n, value), its storage (when newly allocated and large) advised onto huge pages
/// before it is first written.
template <class T>
void assignOnHugePages(std::vector<T>& v, size_t n, const T& value = T{}) {
  if (n * sizeof(T) < kHugePageMinBytes || v.capacity() >= n) {
    v.assign(n, value);
    return;
  }
  std::vector<T> fresh;
  fresh.reserve(n);
  adviseHugePages(fresh.data(), n * sizeof(T));
  fresh.assign(n, value);
  v.swap(fresh);
}

}  // namespace camsim
