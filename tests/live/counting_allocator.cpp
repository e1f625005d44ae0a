#include "counting_allocator.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {

std::atomic<bool> countingAll{ false };
thread_local bool countingHere = false;
std::atomic<long> allocations{ 0 };

// Not inlined, so that a debugger can stop at each counted allocation
// (gdb: break noteAllocation) and show where it came from.
[[gnu::noinline]] void noteAllocation()
{
	allocations.fetch_add(1, std::memory_order_relaxed);
}

void countAllocation()
{
	if (countingHere || countingAll.load(std::memory_order_relaxed))
		noteAllocation();
}

void *allocate(std::size_t size)
{
	countAllocation();
	if (void *p = std::malloc(size == 0 ? 1 : size))
		return p;
	throw std::bad_alloc();
}

} // namespace

void *operator new(std::size_t size)
{
	return allocate(size);
}
void *operator new[](std::size_t size)
{
	return allocate(size);
}
// The nothrow forms too: a library that uses them (LLVM, under Mesa's
// llvmpipe) would otherwise get the sanitizer's allocation and free it here.
void *operator new(std::size_t size, const std::nothrow_t &) noexcept
{
	countAllocation();
	return std::malloc(size == 0 ? 1 : size);
}
void *operator new[](std::size_t size, const std::nothrow_t &tag) noexcept
{
	return operator new(size, tag);
}
void operator delete(void *p, const std::nothrow_t &) noexcept
{
	std::free(p);
}
void operator delete[](void *p, const std::nothrow_t &) noexcept
{
	std::free(p);
}
void operator delete(void *p) noexcept
{
	std::free(p);
}
void operator delete[](void *p) noexcept
{
	std::free(p);
}
void operator delete(void *p, std::size_t) noexcept
{
	std::free(p);
}
void operator delete[](void *p, std::size_t) noexcept
{
	std::free(p);
}

namespace th::test {

void startCountingAllocations(AllocationScope scope)
{
	allocations.store(0);
	if (scope == AllocationScope::AllThreads)
		countingAll.store(true);
	else
		countingHere = true;
}

void stopCountingAllocations()
{
	countingAll.store(false);
	countingHere = false;
}

long countedAllocations()
{
	return allocations.load();
}

} // namespace th::test
