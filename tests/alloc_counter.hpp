// Counts global heap allocations (operator new is replaced in alloc_counter.cpp).
#pragma once
#include <cstddef>

namespace smc::test {
std::size_t allocation_count();
}
