#include "counting_allocator.h"

#include <atomic>
#include <cerrno>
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

// malloc and its kin, counted on the thread that counts (ThisThread scope
// only: every thread's would count Mesa's, which allocates each frame). Not
// under a sanitizer, which owns malloc itself.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) ||                         \
        __has_feature(memory_sanitizer)
#define TH_SANITIZED_MALLOC 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || defined(TH_SANITIZED_MALLOC)
#define TH_COUNT_MALLOC 0
#else
#define TH_COUNT_MALLOC 1
namespace {
std::atomic<long> mallocs{ 0 };
void countMalloc()
{
	if (countingHere)
		mallocs.fetch_add(1, std::memory_order_relaxed);
}
} // namespace
extern "C" {
void *__libc_malloc(std::size_t);
void *__libc_calloc(std::size_t, std::size_t);
void *__libc_realloc(void *, std::size_t);
void *__libc_memalign(std::size_t, std::size_t);
void *malloc(std::size_t size)
{
	countMalloc();
	return __libc_malloc(size);
}
void *calloc(std::size_t n, std::size_t size)
{
	countMalloc();
	return __libc_calloc(n, size);
}
void *realloc(void *p, std::size_t size)
{
	countMalloc();
	return __libc_realloc(p, size);
}
void *memalign(std::size_t alignment, std::size_t size)
{
	countMalloc();
	return __libc_memalign(alignment, size);
}
void *aligned_alloc(std::size_t alignment, std::size_t size)
{
	countMalloc();
	return __libc_memalign(alignment, size);
}
int posix_memalign(void **out, std::size_t alignment, std::size_t size)
{
	countMalloc();
	void *p = __libc_memalign(alignment, size);
	if (!p)
		return ENOMEM;
	*out = p;
	return 0;
}
}
#endif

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
#if TH_COUNT_MALLOC
	mallocs.store(0);
#endif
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

bool countsMallocs()
{
	return TH_COUNT_MALLOC != 0;
}

long countedMallocs()
{
#if TH_COUNT_MALLOC
	return mallocs.load();
#else
	return 0;
#endif
}

} // namespace th::test
