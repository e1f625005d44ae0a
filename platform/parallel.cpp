#include "platform/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace th {

void parallelFor(size_t count, int threads, const std::function<void(size_t)> &body)
{
	size_t workers = threads > 0 ? static_cast<size_t>(threads)
	                             : std::max(1u, std::thread::hardware_concurrency());
	workers = std::min(workers, std::max<size_t>(count, 1));
	std::atomic<size_t> next{ 0 };
	auto work = [&] {
		for (size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1))
			body(i);
	};
	std::vector<std::thread> pool;
	for (size_t w = 1; w < workers; ++w)
		pool.emplace_back(work);
	work();
	for (std::thread &t : pool)
		t.join();
}

} // namespace th
