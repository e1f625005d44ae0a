#pragma once

// A counting global operator new for the allocation tests. Linking
// counting_allocator.cpp into a test executable replaces operator new and
// delete in that executable only; allocations the C libraries make with
// malloc are not counted.

namespace th::test {

enum class AllocationScope {
	ThisThread, // only the thread that started counting
	AllThreads, // every thread, as the live pipeline's stages run on their own
};

// Resets the count and counts every operator new from now on, in `scope`.
void startCountingAllocations(AllocationScope scope);
// Stops counting (on every thread, and on the calling one).
void stopCountingAllocations();
// The operator new calls counted since the last start.
long countedAllocations();

} // namespace th::test
