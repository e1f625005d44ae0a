#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "platform/bounded_queue.h"

namespace th {
namespace {

using namespace std::chrono_literals;

TEST(BoundedQueue, NewestWinsDropsTheOldestAndCountsIt)
{
	BoundedQueue<int> q(3, QueuePolicy::NewestWins);
	for (int i = 0; i < 5; ++i)
		EXPECT_EQ(q.push(int(i)), QueueStatus::Ok);
	EXPECT_EQ(q.size(), 3u);
	EXPECT_EQ(q.dropped(), 2u);
	EXPECT_EQ(q.counts().pushed, 5u);
	int v = -1;
	for (int want = 2; want < 5; ++want) {
		ASSERT_EQ(q.tryPop(v), QueueStatus::Ok);
		EXPECT_EQ(v, want);
	}
	EXPECT_EQ(q.tryPop(v), QueueStatus::Timeout);
	EXPECT_EQ(q.counts().popped, 3u);
}

// A value whose release asks the queue something, as a device buffer's release
// does work of its own: released under the queue's lock, it would deadlock.
struct ReleaseProbe {
	BoundedQueue<ReleaseProbe> *queue = nullptr;
	int id = -1;
	static inline std::vector<int> released;

	ReleaseProbe() = default;
	ReleaseProbe(BoundedQueue<ReleaseProbe> *q, int i) : queue(q), id(i) {}
	ReleaseProbe(ReleaseProbe &&o) noexcept : queue(o.queue), id(o.id) { o.queue = nullptr; }
	ReleaseProbe &operator=(ReleaseProbe &&o) noexcept
	{
		std::swap(queue, o.queue);
		std::swap(id, o.id);
		return *this;
	}
	~ReleaseProbe()
	{
		if (queue) {
			(void)queue->size(); // takes the queue's lock
			released.push_back(id);
		}
	}
};

TEST(BoundedQueue, DroppedAndReplacedValuesAreReleasedOutsideTheLock)
{
	ReleaseProbe::released.clear();
	{
		BoundedQueue<ReleaseProbe> q(2, QueuePolicy::NewestWins);
		for (int i = 0; i < 4; ++i)
			ASSERT_EQ(q.push(ReleaseProbe(&q, i)), QueueStatus::Ok);
		// 0 and 1 were dropped, each released once.
		EXPECT_EQ(ReleaseProbe::released, (std::vector<int>{ 0, 1 }));
		ReleaseProbe out(&q, 99);
		ASSERT_EQ(q.tryPop(out), QueueStatus::Ok); // what `out` held goes
		EXPECT_EQ(out.id, 2);
		EXPECT_EQ(ReleaseProbe::released, (std::vector<int>{ 0, 1, 99 }));
		ASSERT_EQ(q.tryPop(out), QueueStatus::Ok);
		EXPECT_EQ(out.id, 3);
		EXPECT_EQ(ReleaseProbe::released, (std::vector<int>{ 0, 1, 99, 2 }));
		out.queue = nullptr;
	}
	EXPECT_EQ(ReleaseProbe::released.size(), 4u);
}

TEST(BoundedQueue, PopTimesOutWhenEmpty)
{
	BoundedQueue<int> q(2, QueuePolicy::Lossless);
	int v = 0;
	EXPECT_EQ(q.popFor(v, 1ms), QueueStatus::Timeout);
	EXPECT_EQ(q.popUntil(v, BoundedQueue<int>::Clock::now() - 1s), QueueStatus::Timeout);
}

TEST(BoundedQueue, CloseDrainsThenReportsClosed)
{
	BoundedQueue<int> q(4, QueuePolicy::Lossless);
	ASSERT_EQ(q.push(7), QueueStatus::Ok);
	q.close();
	EXPECT_EQ(q.push(8), QueueStatus::Closed);
	int v = 0;
	EXPECT_EQ(q.popFor(v, 1s), QueueStatus::Ok);
	EXPECT_EQ(v, 7);
	EXPECT_EQ(q.popFor(v, 1s), QueueStatus::Closed);
	EXPECT_EQ(q.tryPop(v), QueueStatus::Closed);
}

TEST(BoundedQueue, CloseWakesABlockedPushAndABlockedPop)
{
	BoundedQueue<int> full(1, QueuePolicy::Lossless);
	ASSERT_EQ(full.push(1), QueueStatus::Ok);
	BoundedQueue<int> empty(1, QueuePolicy::NewestWins);
	QueueStatus pushed = QueueStatus::Ok;
	QueueStatus popped = QueueStatus::Ok;
	// Without close() both threads would wait for ever (the pop's deadline is
	// an hour away), so the join below only returns if close() woke them.
	std::thread producer([&] { pushed = full.push(2); });
	std::thread consumer([&] {
		int v = 0;
		popped = empty.popFor(v, 1h);
	});
	full.close();
	empty.close();
	producer.join();
	consumer.join();
	EXPECT_EQ(pushed, QueueStatus::Closed);
	EXPECT_EQ(popped, QueueStatus::Closed);
	EXPECT_EQ(full.size(), 1u);
}

TEST(BoundedQueue, ZeroCapacityMeansOne)
{
	BoundedQueue<int> q(0, QueuePolicy::NewestWins);
	EXPECT_EQ(q.capacity(), 1u);
}

// The lossless queue hands over every value, in order, whatever the threads'
// interleaving.
TEST(BoundedQueue, LosslessStressDeliversEverythingInOrder)
{
	constexpr int kCount = 200'000;
	BoundedQueue<int> q(8, QueuePolicy::Lossless);
	std::thread producer([&] {
		for (int i = 0; i < kCount; ++i)
			ASSERT_EQ(q.push(int(i)), QueueStatus::Ok);
		q.close();
	});
	int expected = 0;
	bool inOrder = true;
	int v = 0;
	while (q.popFor(v, 10s) == QueueStatus::Ok) {
		inOrder = inOrder && v == expected;
		++expected;
	}
	producer.join();
	EXPECT_TRUE(inOrder);
	EXPECT_EQ(expected, kCount);
	EXPECT_EQ(q.dropped(), 0u);
	EXPECT_EQ(q.counts().pushed, uint64_t(kCount));
	EXPECT_EQ(q.counts().popped, uint64_t(kCount));
}

// Newest-wins under contention: whatever was dropped, every value is either
// delivered or counted as dropped, delivered values only increase, and the
// last value pushed is always delivered (nothing newer can displace it).
TEST(BoundedQueue, NewestWinsStressAccountsForEveryValue)
{
	constexpr int kCount = 200'000;
	BoundedQueue<int> q(2, QueuePolicy::NewestWins);
	std::thread producer([&] {
		for (int i = 0; i < kCount; ++i)
			ASSERT_EQ(q.push(int(i)), QueueStatus::Ok);
		q.close();
	});
	uint64_t delivered = 0;
	int last = -1;
	bool increasing = true;
	int v = 0;
	while (q.popFor(v, 10s) == QueueStatus::Ok) {
		increasing = increasing && v > last;
		last = v;
		++delivered;
	}
	producer.join();
	EXPECT_TRUE(increasing);
	EXPECT_EQ(last, kCount - 1);
	EXPECT_EQ(delivered + q.dropped(), uint64_t(kCount));
	EXPECT_EQ(q.counts().popped, delivered);
}

} // namespace
} // namespace th
