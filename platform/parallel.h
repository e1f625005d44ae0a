#pragma once

// One job per index on a small pool of threads (the calling thread works too):
// how batch stages (fixture generation, corpus tracking) use every core.

#include <cstddef>
#include <functional>

namespace th {

// Calls body(i) once for each i in [0, count), from `threads` threads at most
// (0 or less: one per core). Jobs are handed out in index order. Returns when
// all are done; `body` does its own locking of shared state.
void parallelFor(size_t count, int threads, const std::function<void(size_t)> &body);

} // namespace th
