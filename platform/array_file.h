#pragma once

// Versioned, checksummed, self-describing binary files for numeric models (the
// face model, the codebook): a JSON header naming each array with its type and
// shape, the raw arrays, and a CRC-32 over everything. A reader checks the magic,
// the version, every size against the file before allocating, and the checksum,
// and names the file and the fault when it refuses one.
//
//   magic[8] | u32 version | u32 header bytes | header JSON | arrays... | u32 crc32
//
// Little-endian, as on every machine this project runs on (checked at build time).

#include <bit>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

static_assert(std::endian::native == std::endian::little, "array files are little-endian");

enum class ArrayType : uint8_t { F32, F64, I32 };

class ArrayFileWriter
{
public:
	ArrayFileWriter(std::string magic, uint32_t version);

	nlohmann::json &meta() { return meta_; }

	void add(const std::string &name, std::span<const float> data, std::vector<int64_t> shape);
	void add(const std::string &name, std::span<const double> data, std::vector<int64_t> shape);
	void add(const std::string &name, std::span<const int32_t> data,
	         std::vector<int64_t> shape);

	// Serialise (atomically, to a temporary file renamed into place).
	Status write(const fs::path &path) const;
	std::string serialise() const;

private:
	void addRaw(const std::string &name, ArrayType type, const void *data, size_t bytes,
	            std::vector<int64_t> shape);

	std::string magic_;
	uint32_t version_;
	nlohmann::json meta_ = nlohmann::json::object();
	nlohmann::json arrays_ = nlohmann::json::array();
	std::string blob_;
};

class ArrayFileReader
{
public:
	// Reads and verifies the whole file: magic, version in [1, maxVersion], checksum.
	static Result<ArrayFileReader> open(const fs::path &path, const std::string &magic,
	                                    uint32_t maxVersion);
	static Result<ArrayFileReader> parse(std::string data, const std::string &source,
	                                     const std::string &magic, uint32_t maxVersion);

	uint32_t version() const { return version_; }
	const nlohmann::json &meta() const { return meta_; }
	const std::string &source() const { return source_; }

	// The array `name` with exactly `shape` (use -1 for "any" in a dimension).
	Result<std::vector<float>> f32(const std::string &name, std::vector<int64_t> &shape) const;
	Result<std::vector<double>> f64(const std::string &name, std::vector<int64_t> &shape) const;
	Result<std::vector<int32_t>> i32(const std::string &name,
	                                 std::vector<int64_t> &shape) const;

	Error fault(const std::string &what) const
	{
		return { ErrorCode::Corrupt, source_ + ": " + what };
	}

private:
	struct Entry {
		ArrayType type;
		std::vector<int64_t> shape;
		size_t offset;
		size_t bytes;
	};
	Result<const Entry *> find(const std::string &name, ArrayType type,
	                           std::vector<int64_t> &shape) const;

	std::string source_;
	std::string data_;
	uint32_t version_ = 0;
	nlohmann::json meta_;
	std::map<std::string, Entry> entries_;
	size_t blobStart_ = 0;
};

} // namespace th
