#pragma once

// Errors as values (the house rule for library code): a function that can fail
// returns Result<T> (or Status), and only the command line turns an Error into a
// message and an exit code.

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace th {

enum class ErrorCode {
	InvalidArgument, // the caller asked for something malformed
	NotFound,        // a file, device or item does not exist
	Io,              // the operating system refused a read or write
	Corrupt,         // a file exists but its content is wrong
	Unsupported,     // a valid request this build or device cannot serve
	Device,          // hardware (or its stand-in) failed
	Internal,        // a broken invariant of our own
	// Faults of a live device, which a caller handles differently from the rest:
	Timeout,    // a blocked read reached its deadline or was interrupted; try again
	Transient,  // a passing fault (a corrupt buffer, an audio overrun); carry on
	DeviceLost, // the device is gone (unplugged, ENODEV); reopen it or give up
};

const char *errorCodeName(ErrorCode code);

// A fault after which the same source can simply be read again.
inline bool isPassingFault(ErrorCode code)
{
	return code == ErrorCode::Timeout || code == ErrorCode::Transient;
}

class Error
{
public:
	Error(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}

	ErrorCode code() const { return code_; }
	const std::string &message() const { return message_; }

	// Prefix the message with where it happened ("take 0003: ..."), keeping the code.
	Error withContext(const std::string &where) const
	{
		return { code_, where + ": " + message_ };
	}

private:
	ErrorCode code_;
	std::string message_;
};

template <typename T>
class [[nodiscard]] Result
{
public:
	Result(T value) : v_(std::move(value)) {}
	Result(Error error) : v_(std::move(error)) {}

	bool ok() const { return v_.index() == 0; }
	explicit operator bool() const { return ok(); }

	T &value() &
	{
		assert(ok());
		return std::get<0>(v_);
	}
	const T &value() const &
	{
		assert(ok());
		return std::get<0>(v_);
	}
	T &&value() &&
	{
		assert(ok());
		return std::get<0>(std::move(v_));
	}
	T &operator*() & { return value(); }
	const T &operator*() const & { return value(); }
	T *operator->() { return &value(); }
	const T *operator->() const { return &value(); }

	const Error &error() const
	{
		assert(!ok());
		return std::get<1>(v_);
	}

private:
	std::variant<T, Error> v_;
};

// Result of an operation that yields nothing but success or an Error.
class [[nodiscard]] Status
{
public:
	Status() = default;
	Status(Error error) : error_(std::move(error)), failed_(true) {}

	static Status success() { return {}; }

	bool ok() const { return !failed_; }
	explicit operator bool() const { return ok(); }
	const Error &error() const
	{
		assert(failed_);
		return error_;
	}

private:
	Error error_{ ErrorCode::Internal, "" };
	bool failed_ = false;
};

} // namespace th
