// The global operator new of every test executable that links
// marq_test_alloc_counter: counts allocations of the calling thread while
// counting is on (see alloc_counter.h).

#include "support/alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> gAllocations{0};
thread_local bool tCounting = false;

void* countedAlloc(std::size_t size) {
    if (tCounting) gAllocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
    throw std::bad_alloc();
}
}  // namespace

// libstdc++'s nothrow, array and sized forms forward to these, and its aligned
// forms use aligned_alloc/free, which is compatible with free() below.
void* operator new(std::size_t size) { return countedAlloc(size); }
void* operator new[](std::size_t size) { return countedAlloc(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace marq::test {
void startCountingAllocations() {
    gAllocations = 0;
    tCounting = true;
}
long stopCountingAllocations() {
    tCounting = false;
    return gAllocations.load();
}
}  // namespace marq::test
