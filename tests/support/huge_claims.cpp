#include "huge_claims.h"

#include <cstring>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "limited_child.h"
#include "platform/file.h"
#include "temp_dir.h"

namespace th::test {

namespace {

uint32_t getU32(const std::string &s, size_t at)
{
	uint32_t v = 0;
	std::memcpy(&v, s.data() + at, 4);
	return v;
}

void putU32(std::string &s, uint32_t v)
{
	char b[4];
	std::memcpy(b, &v, 4);
	s.append(b, 4);
}

void putU16(std::string &s, uint16_t v)
{
	char b[2];
	std::memcpy(b, &v, 2);
	s.append(b, 2);
}

} // namespace

std::string withHugeArrayClaim(const std::string &file, uint64_t elements)
{
	// magic[8] | u32 version | u32 header bytes | header JSON | arrays | u32 crc32
	if (file.size() < 20)
		throw std::invalid_argument("not an array file");
	const uint32_t headerBytes = getU32(file, 12);
	nlohmann::json header = nlohmann::json::parse(file.substr(16, headerBytes));
	nlohmann::json &first = header.at("arrays").at(0);
	const std::string type = first.at("type");
	const uint64_t size = type == "f64" ? 8 : 4;
	// Two dimensions: the reader allows at most 2^32 in one.
	first["shape"] = { elements >> 16, 65536 };
	first["bytes"] = elements * size;
	const std::string text = header.dump();
	std::string out = file.substr(0, 12);
	putU32(out, static_cast<uint32_t>(text.size()));
	out += text;
	out += file.substr(16 + headerBytes, file.size() - 4 - 16 - headerBytes);
	putU32(out, crc32(out));
	return out;
}

std::string wavClaiming(uint32_t claimedBytes, int samples)
{
	std::string w = "RIFF";
	putU32(w, claimedBytes > 0xFFFFFFFFu - 36 ? 0xFFFFFFFFu : claimedBytes + 36);
	w += "WAVEfmt ";
	putU32(w, 16);
	putU16(w, 1);     // PCM
	putU16(w, 1);     // mono
	putU32(w, 16000); // Hz
	putU32(w, 32000); // bytes a second
	putU16(w, 2);     // block align
	putU16(w, 16);    // bits
	w += "data";
	putU32(w, claimedBytes);
	for (int i = 0; i < samples; ++i)
		putU16(w, static_cast<uint16_t>(i * 37));
	return w;
}

void expectArrayClaimRefused(const std::filesystem::path &valid,
                             const std::function<Status(const std::filesystem::path &)> &load)
{
	std::filesystem::path huge = valid;
	huge.replace_filename("huge-" + valid.filename().string());
	writeText(huge, withHugeArrayClaim(readText(valid)));
	ChildLimits limits;
	limits.extraAddressSpace = kClaimTestAddressSpace;
	const ChildOutcome out = runLimited(limits, [&] { return load(huge); });
	ASSERT_TRUE(out.failedCleanly()) << out.describe();
	EXPECT_NE(out.message.find(huge.string()), std::string::npos) << out.message;
	EXPECT_NE(out.message.find("does not fit"), std::string::npos) << out.message;
}

} // namespace th::test
