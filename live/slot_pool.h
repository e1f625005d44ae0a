#pragma once

// A fixed set of preallocated values that pipeline stages pass between
// threads by reference: a frame is captured into a slot, tracked and rendered in
// it, and handed to every sink at once, without a copy. A `SlotRef` is a
// counted reference; when the last one goes, the slot returns to its pool. The
// pool and its counts are made once, so passing a frame allocates nothing.
//
// Written here rather than with std::shared_ptr because a shared_ptr allocates
// its control block for every new owner set, and a per-frame allocation is what
// the live process must not do.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace th {

template <typename T>
class SlotPool;

template <typename T>
class SlotRef
{
public:
	SlotRef() = default;
	SlotRef(const SlotRef &o) : pool_(o.pool_), index_(o.index_) { retain(); }
	SlotRef(SlotRef &&o) noexcept : pool_(std::exchange(o.pool_, nullptr)), index_(o.index_) {}
	SlotRef &operator=(const SlotRef &o)
	{
		if (this != &o) {
			SlotRef copy(o);
			swap(copy);
		}
		return *this;
	}
	SlotRef &operator=(SlotRef &&o) noexcept
	{
		if (this != &o) {
			SlotRef moved(std::move(o));
			swap(moved);
		}
		return *this;
	}
	~SlotRef() { reset(); }

	void reset()
	{
		if (pool_)
			std::exchange(pool_, nullptr)->release(index_);
	}
	void swap(SlotRef &o) noexcept
	{
		std::swap(pool_, o.pool_);
		std::swap(index_, o.index_);
	}

	explicit operator bool() const { return pool_ != nullptr; }
	T &operator*() const { return pool_->values_[index_]; }
	T *operator->() const { return &pool_->values_[index_]; }
	T *get() const { return pool_ ? &pool_->values_[index_] : nullptr; }

private:
	friend class SlotPool<T>;
	SlotRef(SlotPool<T> *pool, size_t index) : pool_(pool), index_(index) {}
	void retain()
	{
		if (pool_)
			pool_->counts_[index_].fetch_add(1, std::memory_order_relaxed);
	}

	SlotPool<T> *pool_ = nullptr;
	size_t index_ = 0;
};

template <typename T>
class SlotPool
{
public:
	// `size` values, each made by `make` now (preallocate their buffers there).
	SlotPool(size_t size, const std::function<void(T &)> &make = {})
	        : values_(size), counts_(std::make_unique<std::atomic<int>[]>(size))
	{
		free_.reserve(size);
		for (size_t i = 0; i < size; ++i) {
			if (make)
				make(values_[i]);
			counts_[i].store(0);
			free_.push_back(size - 1 - i);
		}
	}
	SlotPool(const SlotPool &) = delete;
	SlotPool &operator=(const SlotPool &) = delete;
	// Every SlotRef must be gone before the pool is.
	~SlotPool() = default;

	// A free slot, or an empty ref when every slot is in use.
	SlotRef<T> tryAcquire()
	{
		std::lock_guard lock(mutex_);
		return takeLocked();
	}

	// Waits for a free slot until `deadline`; an empty ref on timeout.
	SlotRef<T> acquireUntil(std::chrono::steady_clock::time_point deadline)
	{
		std::unique_lock lock(mutex_);
		freed_.wait_until(lock, deadline, [this] { return !free_.empty(); });
		return takeLocked();
	}

	size_t size() const { return values_.size(); }
	size_t available() const
	{
		std::lock_guard lock(mutex_);
		return free_.size();
	}
	// Acquisitions that found no free slot.
	uint64_t exhausted() const { return exhausted_.load(std::memory_order_relaxed); }

private:
	friend class SlotRef<T>;

	SlotRef<T> takeLocked()
	{
		if (free_.empty()) {
			exhausted_.fetch_add(1, std::memory_order_relaxed);
			return {};
		}
		const size_t i = free_.back();
		free_.pop_back();
		counts_[i].store(1, std::memory_order_relaxed);
		return SlotRef<T>(this, i);
	}

	void release(size_t index)
	{
		if (counts_[index].fetch_sub(1, std::memory_order_acq_rel) != 1)
			return;
		{
			std::lock_guard lock(mutex_);
			// Never reallocates: the free list was reserved for every slot.
			free_.push_back(index);
		}
		freed_.notify_one();
	}

	std::vector<T> values_;
	std::unique_ptr<std::atomic<int>[]> counts_;
	mutable std::mutex mutex_;
	std::condition_variable freed_;
	std::vector<size_t> free_;
	std::atomic<uint64_t> exhausted_{ 0 };
};

} // namespace th
