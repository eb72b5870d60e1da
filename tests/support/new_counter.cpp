#include "new_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_new_calls{0};
}  // namespace

// A replacement of the global operator new must get its memory from malloc; this is the
// allocator, not a user of it.
// NOLINTBEGIN(cppcoreguidelines-no-malloc)
void* operator new(std::size_t size) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
// NOLINTEND(cppcoreguidelines-no-malloc)

namespace odilab::test_support {

long new_calls() noexcept {
  return g_new_calls.load(std::memory_order_relaxed);
}

}  // namespace odilab::test_support
