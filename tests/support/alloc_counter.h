#pragma once
/// \file
/// Counts heap allocations made by the calling thread between start and stop.
/// Link the test executable with marq_test_alloc_counter: alloc_counter.cpp
/// replaces the global operator new for the whole executable. Counting is off
/// unless a test switches it on, so gtest itself is unaffected.

namespace marq::test {

void startCountingAllocations();
/// Returns the number of operator new calls since startCountingAllocations().
long stopCountingAllocations();

}  // namespace marq::test
