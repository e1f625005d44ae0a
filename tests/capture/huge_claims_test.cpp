// A take's video whose headers claim a huge frame: the take source
// refuses it before decoding, in a child whose address space is capped (see
// tests/support/limited_child.h).

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "capture/take_frame_source.h"
#include "huge_claims.h"
#include "limited_child.h"
#include "synthetic_take.h"

namespace th {
namespace {

void putU32At(std::string &s, size_t at, uint32_t v)
{
	std::memcpy(s.data() + at, &v, 4);
}

// The AVI's main header and its video stream format both claim `size`.
void claimStreamSize(std::string &avi, uint32_t size)
{
	const size_t avih = avi.find("avih");
	ASSERT_NE(avih, std::string::npos);
	putU32At(avi, avih + 8 + 32, size); // dwWidth
	putU32At(avi, avih + 8 + 36, size); // dwHeight
	const size_t strf = avi.find("strf");
	ASSERT_NE(strf, std::string::npos);
	putU32At(avi, strf + 8 + 4, size); // biWidth
	putU32At(avi, strf + 8 + 8, size); // biHeight
}

// The first frame's JPEG start-of-frame marker claims `size` x `size`.
void claimFirstFrameSize(std::string &avi, uint16_t size)
{
	const size_t chunk = avi.find("00dc");
	ASSERT_NE(chunk, std::string::npos);
	const size_t sof = avi.find("\xff\xc0", chunk);
	ASSERT_NE(sof, std::string::npos);
	// FF C0, length (2), precision (1), height (2, big-endian), width (2).
	for (size_t at : { sof + 5, sof + 7 }) {
		avi[at] = static_cast<char>(size >> 8);
		avi[at + 1] = static_cast<char>(size & 0xff);
	}
}

// Opens take t1 and reads every frame, in a child with a capped address space.
test::ChildOutcome replay(const Corpus &corpus)
{
	test::ChildLimits limits;
	limits.extraAddressSpace = test::kClaimTestAddressSpace;
	return test::runLimited(limits, [&]() -> Status {
		auto src = TakeFrameSource::open(corpus, "t1", "");
		if (!src)
			return src.error();
		Frame frame;
		for (;;) {
			Result<bool> got = (*src)->read(frame);
			if (!got)
				return got.error();
			if (!*got)
				return Status();
		}
	});
}

TEST(HugeClaims, AVideoClaimingAHugeFrameIsRefusedAtOpen)
{
	test::TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	const fs::path video = corpus.takeDir("t1") / "video.avi";
	std::string avi = test::readText(video);
	claimStreamSize(avi, 16000);
	test::writeText(video, avi);
	const test::ChildOutcome out = replay(corpus);
	ASSERT_TRUE(out.failedCleanly()) << out.describe();
	EXPECT_NE(out.message.find(video.string()), std::string::npos) << out.message;
}

TEST(HugeClaims, AFrameClaimingAHugeSizeIsRefusedBeforeItIsDecoded)
{
	test::TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	const fs::path video = corpus.takeDir("t1") / "video.avi";
	std::string avi = test::readText(video);
	claimFirstFrameSize(avi, 16000);
	test::writeText(video, avi);
	const test::ChildOutcome out = replay(corpus);
	ASSERT_TRUE(out.failedCleanly()) << out.describe();
	EXPECT_NE(out.message.find(video.string()), std::string::npos) << out.message;
	EXPECT_NE(out.message.find("frame 0 claims 16000x16000"), std::string::npos) << out.message;
}

} // namespace
} // namespace th
