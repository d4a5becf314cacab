#pragma once
/// \file
/// Counts heap allocations made by the calling thread between start and stop.
/// test_compositor.cpp replaces the global operator new for the whole test
/// executable; counting is off unless a test switches it on, so gtest itself
/// is unaffected.

namespace marq::test {

void startCountingAllocations();
/// Returns the number of operator new calls since startCountingAllocations().
long stopCountingAllocations();

}  // namespace marq::test
