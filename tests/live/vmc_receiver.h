#pragma once

// A VMC receiver for the tests, on 127.0.0.1 and a free port, decoding with
// liblo (an OSC implementation independent of the sender's): records every
// message and where each bundle starts and ends.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include <lo/lo.h>

namespace th::test {

struct Received {
	std::string path;
	std::string types;
	std::vector<std::string> strings;
	std::vector<double> numbers;
};

class Receiver
{
public:
	Receiver()
	{
		server_ = lo_server_thread_new_with_proto(nullptr, LO_UDP, nullptr);
		if (!server_)
			return;
		lo_server_thread_add_method(server_, nullptr, nullptr, &Receiver::onMessage, this);
		lo_server_add_bundle_handlers(lo_server_thread_get_server(server_),
		                              &Receiver::onBundleStart, &Receiver::onBundleEnd,
		                              this);
		lo_server_thread_start(server_);
	}
	~Receiver()
	{
		if (server_)
			lo_server_thread_free(server_);
	}
	bool ok() const { return server_ != nullptr; }
	int port() const { return lo_server_thread_get_port(server_); }

	// Waits (up to a generous limit, never asserted on) for `n` whole bundles.
	bool waitForBundles(int n)
	{
		std::unique_lock lock(mutex_);
		return changed_.wait_for(lock, std::chrono::seconds(10),
		                         [&] { return bundlesEnded_ >= n; });
	}
	std::vector<Received> messages()
	{
		std::lock_guard lock(mutex_);
		return messages_;
	}
	int bundlesStarted()
	{
		std::lock_guard lock(mutex_);
		return bundlesStarted_;
	}

private:
	static int onMessage(const char *path, const char *types, lo_arg **argv, int argc,
	                     lo_message, void *self)
	{
		auto *r = static_cast<Receiver *>(self);
		Received m{ path, types, {}, {} };
		// liblo's arguments sit at 4-byte offsets in the packet, below the union's
		// alignment: read them by bytes.
		for (int i = 0; i < argc; ++i) {
			const auto *bytes = reinterpret_cast<const char *>(argv[i]);
			switch (types[i]) {
			case 's':
				m.strings.emplace_back(bytes);
				break;
			case 'f': {
				float f = 0;
				std::memcpy(&f, bytes, sizeof(f));
				m.numbers.push_back(static_cast<double>(f));
				break;
			}
			case 'i': {
				int32_t v = 0;
				std::memcpy(&v, bytes, sizeof(v));
				m.numbers.push_back(v);
				break;
			}
			default:
				break;
			}
		}
		std::lock_guard lock(r->mutex_);
		r->messages_.push_back(std::move(m));
		return 0;
	}
	static int onBundleStart(lo_timetag, void *self)
	{
		auto *r = static_cast<Receiver *>(self);
		std::lock_guard lock(r->mutex_);
		++r->bundlesStarted_;
		return 0;
	}
	static int onBundleEnd(void *self)
	{
		auto *r = static_cast<Receiver *>(self);
		{
			std::lock_guard lock(r->mutex_);
			++r->bundlesEnded_;
		}
		r->changed_.notify_all();
		return 0;
	}

	lo_server_thread server_ = nullptr;
	std::mutex mutex_;
	std::condition_variable changed_;
	std::vector<Received> messages_;
	int bundlesStarted_ = 0;
	int bundlesEnded_ = 0;
};

} // namespace th::test
