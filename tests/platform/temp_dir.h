#pragma once

// A fresh folder per test, removed afterwards.

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace th::test {

class TempDir
{
public:
	TempDir()
	{
		static std::atomic<int> counter{ 0 };
		path_ = std::filesystem::temp_directory_path() /
		        ("th-test-" + std::to_string(::getpid()) + "-" +
		         std::to_string(counter.fetch_add(1)));
		std::filesystem::remove_all(path_);
		std::filesystem::create_directories(path_);
	}
	~TempDir()
	{
		std::error_code ec;
		std::filesystem::remove_all(path_, ec);
	}
	TempDir(const TempDir &) = delete;
	TempDir &operator=(const TempDir &) = delete;

	const std::filesystem::path &path() const { return path_; }
	std::filesystem::path operator/(const std::string &name) const { return path_ / name; }

private:
	std::filesystem::path path_;
};

inline void writeText(const std::filesystem::path &p, const std::string &text)
{
	std::ofstream(p, std::ios::binary) << text;
}

inline std::string readText(const std::filesystem::path &p)
{
	// (std::istreambuf_iterator trips GCC 12's -Wnull-dereference.)
	std::error_code ec;
	const auto size = std::filesystem::file_size(p, ec);
	if (ec)
		return {};
	std::string text(static_cast<size_t>(size), '\0');
	std::ifstream(p, std::ios::binary).read(text.data(), static_cast<std::streamsize>(size));
	return text;
}

} // namespace th::test
