#pragma once

// A counting global operator new for the allocation tests. Linking
// counting_allocator.cpp into a test executable replaces operator new and
// delete in that executable only, and malloc and its kin too (counted on the
// counting thread only).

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
// malloc, calloc, realloc and the aligned forms (Eigen's and OpenCV's
// buffers), counted since the last start in ThisThread scope; operator new
// counts here too, as it calls malloc. False under a sanitizer, which owns
// malloc: nothing is counted then.
bool countsMallocs();
long countedMallocs();

} // namespace th::test
