#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "platform/array_file.h"
#include "temp_dir.h"

namespace th {
namespace {

constexpr const char *kMagic = "THTEST01";

ArrayFileWriter sampleWriter()
{
	ArrayFileWriter w(kMagic, 3);
	w.meta()["format"] = "test";
	w.meta()["fps"] = 25.5;
	w.meta()["names"] = { "a", "b" };
	const std::vector<float> f{ 1.5f, -2.25f, 3e-8f, std::numeric_limits<float>::max(), 0, 7 };
	const std::vector<double> d{ 1.0 / 3, -1e300, 42 };
	const std::vector<int32_t> i{ -7, 0, std::numeric_limits<int32_t>::max(), 12 };
	w.add("floats", std::span<const float>(f), { 2, 3 });
	w.add("doubles", std::span<const double>(d), { 3 });
	w.add("ints", std::span<const int32_t>(i), { 2, 1, 2 });
	w.add("empty", std::span<const double>(), { 0, 5 });
	return w;
}

// A file assembled by hand, so that tests can put any header in it; the checksum is right.
std::string assemble(const std::string &magic, uint32_t version, const std::string &header,
                     const std::string &blob)
{
	std::string out = magic;
	out.resize(8, ' ');
	const uint32_t size = static_cast<uint32_t>(header.size());
	out.append(reinterpret_cast<const char *>(&version), 4);
	out.append(reinterpret_cast<const char *>(&size), 4);
	out += header;
	out += blob;
	const uint32_t crc = crc32(out);
	out.append(reinterpret_cast<const char *>(&crc), 4);
	return out;
}

TEST(ArrayFile, RoundTrip)
{
	test::TempDir dir;
	const fs::path path = dir / "x.bin";
	ASSERT_TRUE(sampleWriter().write(path));
	Result<ArrayFileReader> r = ArrayFileReader::open(path, kMagic, 3);
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->version(), 3u);
	EXPECT_EQ(r->source(), path.string());
	EXPECT_EQ(r->meta().at("format"), "test");
	EXPECT_EQ(r->meta().at("fps").get<double>(), 25.5);
	EXPECT_EQ(r->meta().at("names").size(), 2u);

	std::vector<int64_t> shape{ 2, 3 };
	Result<std::vector<float>> f = r->f32("floats", shape);
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_EQ(*f, (std::vector<float>{ 1.5f, -2.25f, 3e-8f, std::numeric_limits<float>::max(),
	                                   0, 7 }));
	shape = { -1 };
	Result<std::vector<double>> d = r->f64("doubles", shape);
	ASSERT_TRUE(d);
	EXPECT_EQ(*d, (std::vector<double>{ 1.0 / 3, -1e300, 42 }));
	EXPECT_EQ(shape, (std::vector<int64_t>{ 3 }));
	shape = {}; // no expectation: any shape, reported back
	Result<std::vector<int32_t>> i = r->i32("ints", shape);
	ASSERT_TRUE(i);
	EXPECT_EQ(*i, (std::vector<int32_t>{ -7, 0, std::numeric_limits<int32_t>::max(), 12 }));
	EXPECT_EQ(shape, (std::vector<int64_t>{ 2, 1, 2 }));
	shape = { 0, -1 };
	Result<std::vector<double>> e = r->f64("empty", shape);
	ASSERT_TRUE(e);
	EXPECT_TRUE(e->empty());
	EXPECT_EQ(shape, (std::vector<int64_t>{ 0, 5 }));

	// Byte-identical when written again, and the same as serialise().
	EXPECT_EQ(test::readText(path), sampleWriter().serialise());
	// No temporary file is left beside it.
	int files = 0;
	for ([[maybe_unused]] const auto &entry : fs::directory_iterator(dir.path()))
		++files;
	EXPECT_EQ(files, 1);
}

TEST(ArrayFile, ShortMagicIsPadded)
{
	ArrayFileWriter w("ABC", 1);
	const std::string bytes = w.serialise();
	EXPECT_EQ(bytes.substr(0, 8), "ABC     ");
	EXPECT_TRUE(ArrayFileReader::parse(bytes, "mem", "ABC", 1));
}

TEST(ArrayFile, ArrayLookupsNameTheSourceAndTheFault)
{
	Result<ArrayFileReader> r =
	        ArrayFileReader::parse(sampleWriter().serialise(), "model.bin", kMagic, 3);
	ASSERT_TRUE(r);
	std::vector<int64_t> shape;
	Result<std::vector<float>> missing = r->f32("nothing", shape);
	ASSERT_FALSE(missing);
	EXPECT_EQ(missing.error().code(), ErrorCode::Corrupt);
	EXPECT_EQ(missing.error().message(), "model.bin: array nothing is missing");
	Result<std::vector<double>> wrongType = r->f64("floats", shape);
	ASSERT_FALSE(wrongType);
	EXPECT_EQ(wrongType.error().message(),
	          "model.bin: array floats has type f32, expected f64");
	shape = { 3, 2 };
	Result<std::vector<float>> wrongShape = r->f32("floats", shape);
	ASSERT_FALSE(wrongShape);
	EXPECT_EQ(wrongShape.error().message(), "model.bin: array floats has an unexpected shape");
	shape = { 2 };
	EXPECT_FALSE(r->f32("floats", shape)); // wrong rank
	shape = { 2, 3, 1 };
	EXPECT_FALSE(r->f32("floats", shape));
}

TEST(ArrayFile, RefusesDamagedAndForeignFiles)
{
	test::TempDir dir;
	const std::string good = sampleWriter().serialise();
	struct Case {
		const char *name;
		std::string bytes;
		const char *fault;
	};
	std::string flipped = good;
	flipped[good.size() / 2] ^= 0x01;
	std::string newer = good;
	const uint32_t v9 = 9;
	std::memcpy(newer.data() + 8, &v9, 4);
	std::string v0 = good;
	std::memset(v0.data() + 8, 0, 4);
	const std::vector<Case> cases = {
		{ "truncated", good.substr(0, good.size() - 7), "checksum" },
		{ "flipped", flipped, "checksum" },
		{ "zeros", std::string(good.size(), '\0'), "not a THTEST01 file" },
		{ "magic", ArrayFileWriter("OTHERMAG", 3).serialise(), "not a THTEST01 file" },
		{ "short", good.substr(0, 12), "too short" },
		{ "empty", "", "too short" },
		{ "newer", newer, "format version 9" },
		{ "version0", v0, "format version 0" },
	};
	for (const Case &c : cases) {
		const fs::path path = dir / c.name;
		test::writeText(path, c.bytes);
		Result<ArrayFileReader> r = ArrayFileReader::open(path, kMagic, 3);
		ASSERT_FALSE(r) << c.name;
		EXPECT_EQ(r.error().code(), ErrorCode::Corrupt) << c.name;
		EXPECT_EQ(r.error().message().rfind(path.string() + ": ", 0), 0u)
		        << r.error().message();
		EXPECT_NE(r.error().message().find(c.fault), std::string::npos)
		        << r.error().message();
		// Printable whatever the file held.
		for (char ch : r.error().message())
			ASSERT_TRUE(ch >= 0x20 && ch <= 0x7e)
			        << c.name << ": " << r.error().message();
	}
	Result<ArrayFileReader> missing = ArrayFileReader::open(dir / "missing", kMagic, 3);
	ASSERT_FALSE(missing);
	EXPECT_EQ(missing.error().code(), ErrorCode::NotFound);
	EXPECT_NE(missing.error().message().find((dir / "missing").string()), std::string::npos);
	Result<ArrayFileReader> folder = ArrayFileReader::open(dir.path(), kMagic, 3);
	ASSERT_FALSE(folder);
}

TEST(ArrayFile, RefusesHeadersThatDoNotFitTheFile)
{
	// Valid checksums around headers that lie: each must be refused before any
	// array is read, with the source named.
	const std::string blob(16, '\x01');
	auto header = [](const std::string &arrays) {
		return std::string("{\"meta\":{},\"arrays\":[") + arrays + "]}";
	};
	const std::vector<std::pair<std::string, std::string>> cases = {
		{ "{not json", "not valid JSON" },
		{ "[1,2]", "not valid JSON" },
		{ "{\"meta\":{}}", "not valid JSON" },
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[5],\"offset\":0,\"bytes\":"
		         "20}"),
		  "does not fit" },
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[2],\"offset\":12,\"bytes\":"
		         "8}"),
		  "does not fit" },
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[3],\"offset\":0,\"bytes\":"
		         "8}"),
		  "does not fit" },
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[2],\"offset\":"
		         "18446744073709551615,"
		         "\"bytes\":8}"),
		  "does not fit" },
		{ header("{\"name\":\"a\",\"type\":\"f16\",\"shape\":[2],\"offset\":0,\"bytes\":"
		         "4}"),
		  "unknown array type" },
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[-2],\"offset\":0,\"bytes\":"
		         "8}"),
		  "bad array dimension" },
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[2.5],\"offset\":0,\"bytes\":"
		         "8}"),
		  "bad array dimension" },
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[2],\"offset\":-1,\"bytes\":"
		         "8}"),
		  "malformed array entry" },
		{ header("{\"name\":7,\"type\":\"f32\",\"shape\":[2],\"offset\":0,\"bytes\":8}"),
		  "malformed array entry" },
		{ header("3"), "malformed array entry" },
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[2],\"offset\":0,\"bytes\":8},"
		         "{\"name\":\"a\",\"type\":\"f32\",\"shape\":[2],\"offset\":8,\"bytes\":"
		         "8}"),
		  "array a appears twice" },
		// 2^32 x 2^32 elements would wrap a 64-bit element count to zero.
		{ header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":[4294967296,4294967296],"
		         "\"offset\":0,\"bytes\":0}"),
		  "too large" },
		{ header("{\"name\":\"a\",\"type\":\"f64\",\"shape\":[65536,65536,65536],"
		         "\"offset\":0,"
		         "\"bytes\":0}"),
		  "too large" },
	};
	// Nesting that would overflow the stack when the metadata is copied.
	const std::string deep = std::string(100000, '[') + std::string(100000, ']');
	const std::string deepObjects = [] {
		std::string out;
		for (int i = 0; i < 5000; i++)
			out += "{\"a\":";
		out += "1";
		for (int i = 0; i < 5000; i++)
			out += "}";
		return out;
	}();
	std::vector<std::pair<std::string, std::string>> all = cases;
	all.emplace_back("{\"meta\":" + deep + ",\"arrays\":[]}", "nested deeper than 64");
	all.emplace_back("{\"meta\":" + deepObjects + ",\"arrays\":[]}", "nested deeper than 64");
	for (const auto &[h, fault] : all) {
		Result<ArrayFileReader> r = ArrayFileReader::parse(assemble(kMagic, 1, h, blob),
		                                                   "crafted.bin", kMagic, 1);
		ASSERT_FALSE(r) << h;
		EXPECT_EQ(r.error().code(), ErrorCode::Corrupt) << h;
		EXPECT_EQ(r.error().message().rfind("crafted.bin: ", 0), 0u) << r.error().message();
		EXPECT_NE(r.error().message().find(fault), std::string::npos)
		        << h << "\n"
		        << r.error().message();
	}
	// A header size beyond the file.
	std::string lying = assemble(kMagic, 1, header(""), blob);
	const uint32_t huge = 1u << 30;
	std::memcpy(lying.data() + 12, &huge, 4);
	const uint32_t crc = crc32(std::string_view(lying.data(), lying.size() - 4));
	std::memcpy(lying.data() + lying.size() - 4, &crc, 4);
	Result<ArrayFileReader> r = ArrayFileReader::parse(lying, "crafted.bin", kMagic, 1);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("header size"), std::string::npos)
	        << r.error().message();
	// And the honest version of the same file is accepted.
	EXPECT_TRUE(
	        ArrayFileReader::parse(assemble(kMagic, 1,
	                                        header("{\"name\":\"a\",\"type\":\"f32\",\"shape\":"
	                                               "[2,2],\"offset\":0,\"bytes\":16}"),
	                                        blob),
	                               "crafted.bin", kMagic, 1));
}

} // namespace
} // namespace th
