#pragma once

// A bounded queue between two pipeline stages, with the two policies a live
// process needs: video is newest-wins (a slow consumer sees the latest frame, and
// every frame it never saw is counted), audio is lossless (the producer waits
// rather than lose a sample). The storage is a ring allocated once, so pushing and
// popping allocate nothing; values are moved in and out.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <utility>
#include <vector>

namespace th {

enum class QueuePolicy {
	NewestWins, // push never blocks; when full the oldest value is dropped and counted
	Lossless,   // push blocks while full, until a pop makes room or close()
};

enum class QueueStatus {
	Ok,
	Closed,  // close() was called: nothing more goes in (pop drains what is left)
	Timeout, // the deadline passed with nothing to pop
};

struct QueueCounts {
	uint64_t pushed = 0;
	uint64_t popped = 0;
	uint64_t dropped = 0;
};

template <typename T>
class BoundedQueue
{
public:
	using Clock = std::chrono::steady_clock;

	// `capacity` >= 1 slots, each default-constructed now.
	BoundedQueue(size_t capacity, QueuePolicy policy)
	        : slots_(capacity == 0 ? 1 : capacity), policy_(policy)
	{}
	BoundedQueue(const BoundedQueue &) = delete;
	BoundedQueue &operator=(const BoundedQueue &) = delete;

	size_t capacity() const { return slots_.size(); }
	QueuePolicy policy() const { return policy_; }

	// Closed when the queue was closed (the value is not taken). A newest-wins push
	// into a full queue drops the oldest value and counts it.
	QueueStatus push(T &&value)
	{
		std::unique_lock lock(mutex_);
		if (policy_ == QueuePolicy::Lossless)
			notFull_.wait(lock, [this] { return closed_ || size_ < slots_.size(); });
		if (closed_)
			return QueueStatus::Closed;
		if (size_ == slots_.size()) {
			// The oldest value trades places with the new one and is released
			// with `value`, after the lock: a device buffer's release (an ioctl)
			// must not hold up the other stage.
			std::swap(value, slots_[head_]);
			head_ = (head_ + 1) % slots_.size();
			++counts_.dropped;
		} else {
			slots_[(head_ + size_) % slots_.size()] = std::move(value);
			++size_;
		}
		++counts_.pushed;
		lock.unlock();
		notEmpty_.notify_one();
		return QueueStatus::Ok;
	}

	// Waits until a value is there, the deadline passes or the queue is closed and
	// empty. Values pushed before close() are still delivered.
	QueueStatus popUntil(T &out, Clock::time_point deadline)
	{
		std::unique_lock lock(mutex_);
		if (!notEmpty_.wait_until(lock, deadline, [this] { return closed_ || size_ > 0; }))
			return QueueStatus::Timeout;
		if (size_ == 0)
			return QueueStatus::Closed;
		takeLocked(out, lock);
		return QueueStatus::Ok;
	}

	template <typename Rep, typename Period>
	QueueStatus popFor(T &out, std::chrono::duration<Rep, Period> timeout)
	{
		return popUntil(out, Clock::now() + timeout);
	}

	// Timeout at once when empty.
	QueueStatus tryPop(T &out)
	{
		std::unique_lock lock(mutex_);
		if (size_ == 0)
			return closed_ ? QueueStatus::Closed : QueueStatus::Timeout;
		takeLocked(out, lock);
		return QueueStatus::Ok;
	}

	// Wakes every waiter: blocked pushes return Closed, pops drain and then do.
	void close()
	{
		{
			std::lock_guard lock(mutex_);
			closed_ = true;
		}
		notEmpty_.notify_all();
		notFull_.notify_all();
	}

	bool closed() const
	{
		std::lock_guard lock(mutex_);
		return closed_;
	}
	size_t size() const
	{
		std::lock_guard lock(mutex_);
		return size_;
	}
	// Values accepted, delivered, and dropped (newest-wins only) so far.
	QueueCounts counts() const
	{
		std::lock_guard lock(mutex_);
		return counts_;
	}
	uint64_t dropped() const { return counts().dropped; }

private:
	void takeLocked(T &out, std::unique_lock<std::mutex> &lock)
	{
		// What `out` held is released on return, after the lock (see push).
		[[maybe_unused]] T previous = std::move(out);
		out = std::move(slots_[head_]);
		head_ = (head_ + 1) % slots_.size();
		--size_;
		++counts_.popped;
		lock.unlock();
		notFull_.notify_one();
	}

	mutable std::mutex mutex_;
	std::condition_variable notEmpty_;
	std::condition_variable notFull_;
	std::vector<T> slots_;
	const QueuePolicy policy_;
	size_t head_ = 0;
	size_t size_ = 0;
	bool closed_ = false;
	QueueCounts counts_;
};

} // namespace th
