#pragma once
// Counts heap allocations of this thread: malloc/calloc/realloc (wrapped at link time with
// -Wl,--wrap, which catches Eigen's allocations) and the global operator new.

#include <cstddef>

namespace tether::test {

/// Allocations made by the calling thread so far.
std::size_t allocationCount();

}  // namespace tether::test
