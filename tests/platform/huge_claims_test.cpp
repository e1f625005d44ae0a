// Headers that claim many gigabytes are refused before anything is allocated:
// each read runs in a child whose address space is capped at a
// GiB more than it has (under a sanitizer, which reserves its own address
// space, a single allocation over a GiB is a failure instead).

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "huge_claims.h"
#include "limited_child.h"
#include "platform/array_file.h"
#include "platform/wav.h"
#include "temp_dir.h"

namespace th {
namespace {

using test::ChildOutcome;

test::ChildLimits memoryLimit()
{
	test::ChildLimits limits;
	limits.extraAddressSpace = test::kClaimTestAddressSpace;
	return limits;
}

TEST(HugeClaims, AnArrayFileClaimingSixtyFourGigabytesIsRefused)
{
	test::TempDir dir;
	std::vector<float> values(100, 1.5f);
	ArrayFileWriter writer("THTEST01", 1);
	writer.add("values", values, { 100 });
	const fs::path path = dir / "huge.thm";
	test::writeText(path, test::withHugeArrayClaim(writer.serialise()));
	const ChildOutcome out = test::runLimited(memoryLimit(), [&]() -> Status {
		Result<ArrayFileReader> r = ArrayFileReader::open(path, "THTEST01", 1);
		if (!r)
			return r.error();
		std::vector<int64_t> shape{ -1 };
		Result<std::vector<float>> v = r->f32("values", shape);
		if (!v)
			return v.error();
		return Status();
	});
	ASSERT_TRUE(out.failedCleanly()) << out.describe();
	EXPECT_NE(out.message.find(path.string()), std::string::npos) << out.message;
	EXPECT_NE(out.message.find("does not fit"), std::string::npos) << out.message;
}

TEST(HugeClaims, AWavFileClaimingGigabytesReadsOnlyWhatItHolds)
{
	// A data chunk of 4 GiB, 2 GiB and 1 GiB claimed over 800 real samples: the
	// reader must take the file's own length, not the claim.
	for (uint32_t claim : { 0xFFFFFFF0u, 0x7FFFFFFEu, 0x40000000u }) {
		SCOPED_TRACE("data chunk claims " + std::to_string(claim) + " bytes");
		test::TempDir dir;
		const fs::path path = dir / "huge.wav";
		test::writeText(path, test::wavClaiming(claim, 800));
		const ChildOutcome out = test::runLimited(memoryLimit(), [&]() -> Status {
			Result<AudioInfo> info = probeWav(path);
			if (!info)
				return info.error();
			Result<AudioClip> clip = readWav(path);
			if (!clip)
				return clip.error();
			if (clip->samples.size() > 800)
				return Error{ ErrorCode::Internal,
					      "read " + std::to_string(clip->samples.size()) +
					              " samples from a file of 800" };
			return Status();
		});
		// Either answer is right, reading the 800 samples or refusing the file
		// naming it; running out of memory or crashing is not.
		if (out.failedCleanly())
			EXPECT_NE(out.message.find(path.string()), std::string::npos)
			        << out.message;
		else
			EXPECT_TRUE(out.ok()) << out.describe();
	}
}

} // namespace
} // namespace th
