#include "platform/array_file.h"

#include <cstring>

#include "platform/json_limits.h"

namespace th {

namespace {

const char *typeName(ArrayType t)
{
	switch (t) {
	case ArrayType::F32:
		return "f32";
	case ArrayType::F64:
		return "f64";
	case ArrayType::I32:
		return "i32";
	}
	return "?";
}

size_t typeSize(ArrayType t)
{
	return t == ArrayType::F64 ? 8 : 4;
}

void putU32(std::string &out, uint32_t v)
{
	char b[4];
	std::memcpy(b, &v, 4);
	out.append(b, 4);
}

uint32_t getU32(const std::string &s, size_t at)
{
	uint32_t v;
	std::memcpy(&v, s.data() + at, 4);
	return v;
}

constexpr size_t kMaxHeader = 16u << 20;

} // namespace

ArrayFileWriter::ArrayFileWriter(std::string magic, uint32_t version)
        : magic_(std::move(magic)), version_(version)
{
	magic_.resize(8, ' ');
}

void ArrayFileWriter::addRaw(const std::string &name, ArrayType type, const void *data,
                             size_t bytes, std::vector<int64_t> shape)
{
	nlohmann::json e;
	e["name"] = name;
	e["type"] = typeName(type);
	e["shape"] = shape;
	e["offset"] = blob_.size();
	e["bytes"] = bytes;
	arrays_.push_back(e);
	blob_.append(static_cast<const char *>(data), bytes);
}

void ArrayFileWriter::add(const std::string &name, std::span<const float> d,
                          std::vector<int64_t> shape)
{
	addRaw(name, ArrayType::F32, d.data(), d.size_bytes(), std::move(shape));
}

void ArrayFileWriter::add(const std::string &name, std::span<const double> d,
                          std::vector<int64_t> shape)
{
	addRaw(name, ArrayType::F64, d.data(), d.size_bytes(), std::move(shape));
}

void ArrayFileWriter::add(const std::string &name, std::span<const int32_t> d,
                          std::vector<int64_t> shape)
{
	addRaw(name, ArrayType::I32, d.data(), d.size_bytes(), std::move(shape));
}

std::string ArrayFileWriter::serialise() const
{
	nlohmann::json header;
	header["meta"] = meta_;
	header["arrays"] = arrays_;
	const std::string h = header.dump();
	std::string out;
	out.reserve(16 + h.size() + blob_.size() + 4);
	out.append(magic_);
	putU32(out, version_);
	putU32(out, static_cast<uint32_t>(h.size()));
	out.append(h);
	out.append(blob_);
	putU32(out, crc32(out));
	return out;
}

Status ArrayFileWriter::write(const fs::path &path) const
{
	return writeFileAtomic(path, serialise());
}

Result<ArrayFileReader> ArrayFileReader::open(const fs::path &path, const std::string &magic,
                                              uint32_t maxVersion)
{
	Result<std::string> data = readFile(path, uint64_t{ 4 } << 30);
	if (!data)
		return data.error();
	return parse(std::move(*data), path.string(), magic, maxVersion);
}

Result<ArrayFileReader> ArrayFileReader::parse(std::string data, const std::string &source,
                                               const std::string &magicIn, uint32_t maxVersion)
{
	ArrayFileReader r;
	r.source_ = source;
	std::string magic = magicIn;
	magic.resize(8, ' ');
	if (data.size() < 20)
		return r.fault("too short to be a talkinghead file (" +
		               std::to_string(data.size()) + " bytes)");
	if (data.compare(0, 8, magic) != 0) {
		// Printable, so that a binary or zeroed file does not put NULs in the message.
		std::string start(data.data(), 8);
		for (char &c : start)
			if (c < 0x20 || c > 0x7e)
				c = '?';
		return r.fault("not a " + magicIn + " file (it starts with \"" + start + "\")");
	}
	r.version_ = getU32(data, 8);
	if (r.version_ < 1 || r.version_ > maxVersion)
		return r.fault("format version " + std::to_string(r.version_) +
		               " is not one this build reads (1 to " + std::to_string(maxVersion) +
		               ")");
	const uint32_t stored = getU32(data, data.size() - 4);
	const uint32_t actual = crc32(std::string_view(data.data(), data.size() - 4));
	if (stored != actual)
		return r.fault("checksum mismatch: the file is truncated or damaged");
	const size_t headerBytes = getU32(data, 12);
	if (headerBytes > kMaxHeader || 16 + headerBytes > data.size() - 4)
		return r.fault("header size " + std::to_string(headerBytes) +
		               " does not fit the file");
	const std::string_view headerText(data.data() + 16, headerBytes);
	if (Status s = checkJsonDepth(headerText, "header"); !s)
		return r.fault(s.error().message());
	nlohmann::json header = nlohmann::json::parse(
	        data.begin() + 16, data.begin() + 16 + static_cast<long>(headerBytes), nullptr,
	        false);
	if (header.is_discarded() || !header.is_object() || !header.contains("arrays") ||
	    !header["arrays"].is_array())
		return r.fault("header is not valid JSON");
	r.meta_ = header.value("meta", nlohmann::json::object());
	r.blobStart_ = 16 + headerBytes;
	const size_t blobBytes = data.size() - 4 - r.blobStart_;
	for (const nlohmann::json &e : header["arrays"]) {
		if (!e.is_object() || !e.contains("name") || !e["name"].is_string() ||
		    !e.contains("type") || !e["type"].is_string() || !e.contains("shape") ||
		    !e["shape"].is_array() || !e.contains("offset") ||
		    !e["offset"].is_number_unsigned() || !e.contains("bytes") ||
		    !e["bytes"].is_number_unsigned())
			return r.fault("malformed array entry in the header");
		Entry en{};
		const std::string t = e["type"];
		if (t == "f32")
			en.type = ArrayType::F32;
		else if (t == "f64")
			en.type = ArrayType::F64;
		else if (t == "i32")
			en.type = ArrayType::I32;
		else
			return r.fault("unknown array type " + t);
		uint64_t count = 1;
		for (const nlohmann::json &dim : e["shape"]) {
			if (!dim.is_number_integer() || dim.get<int64_t>() < 0 ||
			    dim.get<int64_t>() > (int64_t{ 1 } << 32))
				return r.fault("bad array dimension");
			en.shape.push_back(dim.get<int64_t>());
			// Checked before multiplying: 2^34 * 2^32 would wrap to a small count.
			const uint64_t d = static_cast<uint64_t>(dim.get<int64_t>());
			if (d != 0 && count > (uint64_t{ 1 } << 34) / d)
				return r.fault("array too large");
			count *= d;
		}
		en.offset = e["offset"].get<size_t>();
		en.bytes = e["bytes"].get<size_t>();
		if (en.bytes != count * typeSize(en.type) || en.offset > blobBytes ||
		    en.bytes > blobBytes - en.offset)
			return r.fault("array " + e["name"].get<std::string>() +
			               " does not fit its declared size");
		if (!r.entries_.emplace(e["name"].get<std::string>(), en).second)
			return r.fault("array " + e["name"].get<std::string>() + " appears twice");
	}
	r.data_ = std::move(data);
	return r;
}

Result<const ArrayFileReader::Entry *>
ArrayFileReader::find(const std::string &name, ArrayType type, std::vector<int64_t> &shape) const
{
	auto it = entries_.find(name);
	if (it == entries_.end())
		return fault("array " + name + " is missing");
	const Entry &e = it->second;
	if (e.type != type)
		return fault("array " + name + " has type " + typeName(e.type) + ", expected " +
		             typeName(type));
	if (!shape.empty()) {
		bool ok = shape.size() == e.shape.size();
		for (size_t i = 0; ok && i < shape.size(); ++i)
			ok = shape[i] < 0 || shape[i] == e.shape[i];
		if (!ok)
			return fault("array " + name + " has an unexpected shape");
	}
	shape = e.shape;
	return &e;
}

template <typename T>
static std::vector<T> copyOut(const std::string &data, size_t at, size_t bytes)
{
	std::vector<T> v(bytes / sizeof(T));
	if (bytes > 0) // an empty vector's data() may be null, and memcpy must not see it
		std::memcpy(v.data(), data.data() + at, bytes);
	return v;
}

Result<std::vector<float>> ArrayFileReader::f32(const std::string &name,
                                                std::vector<int64_t> &shape) const
{
	Result<const Entry *> e = find(name, ArrayType::F32, shape);
	if (!e)
		return e.error();
	return copyOut<float>(data_, blobStart_ + (*e)->offset, (*e)->bytes);
}

Result<std::vector<double>> ArrayFileReader::f64(const std::string &name,
                                                 std::vector<int64_t> &shape) const
{
	Result<const Entry *> e = find(name, ArrayType::F64, shape);
	if (!e)
		return e.error();
	return copyOut<double>(data_, blobStart_ + (*e)->offset, (*e)->bytes);
}

Result<std::vector<int32_t>> ArrayFileReader::i32(const std::string &name,
                                                  std::vector<int64_t> &shape) const
{
	Result<const Entry *> e = find(name, ArrayType::I32, shape);
	if (!e)
		return e.error();
	return copyOut<int32_t>(data_, blobStart_ + (*e)->offset, (*e)->bytes);
}

} // namespace th
