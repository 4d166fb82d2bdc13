// Counts the calling program's heap allocations (operator new in its plain, array, aligned and
// nothrow forms, replaced in alloc_counter.cc for the test program that links it).
#pragma once

#include <cstdint>

namespace legi::test {

// allocations through operator new since the program started
int64_t Allocations();

}  // namespace legi::test
