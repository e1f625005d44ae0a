// A take whose recorder was killed (SIGKILL in a forked child, so nothing of
// the writer's own clean-up runs) is repaired up to its last flush: frames
// byte for byte, audio sample for sample, and the result passes corpus check.

#include <csignal>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "capture/corpus_check.h"
#include "capture/corpus_layout.h"
#include "capture/take_repair.h"
#include "capture/video_packet_reader.h"
#include "platform/frames_csv.h"
#include "platform/wav.h"
#include "synthetic_take.h"

namespace th {
namespace {

using test::SyntheticSpec;
using test::TempDir;

std::vector<uint8_t> jpegOf(int frame)
{
	std::vector<uint8_t> bytes;
	cv::imencode(".jpg", test::syntheticImage(frame), bytes, { cv::IMWRITE_JPEG_QUALITY, 90 });
	return bytes;
}

// What the killed recorder wrote: 50 fps, 8 kHz, 160 samples a frame.
constexpr int kSamplesPerFrame = 160;
int16_t sampleAt(int64_t i)
{
	return static_cast<int16_t>((i * 37) % 20000 - 10000);
}

// In a child: records `frames` frames with their audio, flushing after every
// `flushEvery` frames, then dies by SIGKILL without another flush.
void recordAndDie(const fs::path &corpusDir, int frames, int flushEvery)
{
	const pid_t pid = fork();
	ASSERT_GE(pid, 0);
	if (pid == 0) {
		Result<Corpus> c = Corpus::open(corpusDir);
		if (!c)
			_exit(10);
		TakeInfo info;
		info.id = "cut";
		info.transcript = "a take cut short";
		info.source = "test";
		auto w = TakeWriter::begin(*c, info);
		if (!w)
			_exit(11);
		(*w)->setAudioStartNs(4'990'000'000);
		std::vector<int16_t> block(kSamplesPerFrame);
		for (int f = 0; f < frames; f++) {
			if (!(*w)->writeEncodedFrame(jpegOf(f), 5'000'000'000 + f * 20'000'000LL))
				_exit(12);
			for (int k = 0; k < kSamplesPerFrame; k++)
				block[static_cast<size_t>(k)] = sampleAt(f * kSamplesPerFrame + k);
			if (!(*w)->writeAudio(block))
				_exit(13);
			if ((f + 1) % flushEvery == 0 && !(*w)->flush())
				_exit(14);
		}
		raise(SIGKILL);
		_exit(15);
	}
	int status = 0;
	ASSERT_EQ(waitpid(pid, &status, 0), pid);
	ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
	        << "child exited with " << WEXITSTATUS(status);
}

class TakeRepairTest : public ::testing::Test
{
protected:
	void SetUp() override
	{
		SyntheticSpec spec;
		Result<Corpus> c = Corpus::create(dir_ / "corpus", test::syntheticCorpusInfo(spec));
		ASSERT_TRUE(c) << c.error().message();
	}
	fs::path corpusDir() const { return dir_ / "corpus"; }

	TempDir dir_;
};

TEST_F(TakeRepairTest, AKilledTakeIsRecoveredUpToItsLastFlush)
{
	recordAndDie(corpusDir(), 23, 5); // frames 20-22 were never flushed
	Result<Corpus> c = Corpus::open(corpusDir());
	ASSERT_TRUE(c);
	ASSERT_EQ(partialTakes(*c), std::vector<std::string>{ "cut" });
	// Before the repair, corpus check names the partial take.
	std::vector<CheckFault> before = checkCorpus(corpusDir());
	ASSERT_EQ(before.size(), 1u);
	EXPECT_NE(before[0].fault.find("partial take"), std::string::npos);

	Result<TakeRepair> r = repairPartialTake(*c, "cut");
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->framesFound, 20);
	EXPECT_EQ(r->framesKept, 20);
	EXPECT_EQ(r->audioFramesKept, 20 * kSamplesPerFrame);
	EXPECT_DOUBLE_EQ(r->seconds, 0.4);
	EXPECT_FALSE(fs::exists(c->partialTakeDir("cut")));
	EXPECT_FALSE(fs::exists(c->repairTakeDir("cut")));
	EXPECT_TRUE(checkCorpus(corpusDir()).empty());

	// The frames as written, byte for byte, with their times.
	auto reader = VideoPacketReader::open(c->takeDir("cut") / corpus_file::kVideo);
	ASSERT_TRUE(reader);
	std::vector<uint8_t> packet;
	for (int f = 0; f < 20; f++) {
		Result<bool> got = (*reader)->next(packet);
		ASSERT_TRUE(got && *got) << f;
		EXPECT_EQ(packet, jpegOf(f)) << f;
	}
	Result<bool> end = (*reader)->next(packet);
	EXPECT_TRUE(end && !*end);
	Result<std::vector<int64_t>> times =
	        readFramesCsv(c->takeDir("cut") / corpus_file::kFrames);
	ASSERT_TRUE(times);
	ASSERT_EQ(times->size(), 20u);
	EXPECT_EQ((*times)[19], 5'000'000'000 + 19 * 20'000'000LL);
	// The audio sample for sample, and its start.
	Result<AudioClip> audio = readWav(c->takeDir("cut") / corpus_file::kAudio);
	ASSERT_TRUE(audio);
	ASSERT_EQ(audio->samples.size(), size_t{ 20 * kSamplesPerFrame });
	for (size_t i = 0; i < audio->samples.size(); i++)
		ASSERT_EQ(audio->samples[i], sampleAt(static_cast<int64_t>(i))) << i;
	Result<TakeInfo> info = c->readTake("cut");
	ASSERT_TRUE(info);
	EXPECT_TRUE(info->complete);
	EXPECT_EQ(info->frameCount, 20);
	EXPECT_EQ(info->audioStartNs, 4'990'000'000);
	EXPECT_EQ(info->transcript, "a take cut short");
	Result<Corpus> reopened = Corpus::open(corpusDir());
	ASSERT_TRUE(reopened);
	EXPECT_EQ(reopened->info().takes, std::vector<std::string>{ "cut" });
}

TEST_F(TakeRepairTest, ATornRowAndATornFrameAreLeftOut)
{
	recordAndDie(corpusDir(), 10, 10);
	Result<Corpus> c = Corpus::open(corpusDir());
	ASSERT_TRUE(c);
	const fs::path partial = c->partialTakeDir("cut");
	// What a kill in the middle of the next flush leaves: the row of a
	// frame whose bytes were cut off, and half the next row.
	{
		std::ofstream(partial / corpus_file::kFrames, std::ios::app)
		        << "10,5200000000\n11,52200";
		std::ofstream avi(partial / corpus_file::kVideo, std::ios::app | std::ios::binary);
		const std::vector<uint8_t> next = jpegOf(10);
		const char head[8] = { '0',
			               '0',
			               'd',
			               'c',
			               static_cast<char>(next.size() & 0xff),
			               static_cast<char>((next.size() >> 8) & 0xff),
			               0,
			               0 };
		avi.write(head, 8);
		avi.write(reinterpret_cast<const char *>(next.data()), 100);
	}
	Result<TakeRepair> r = repairPartialTake(*c, "cut");
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->framesFound, 11);
	EXPECT_EQ(r->packetsFound, 10);
	EXPECT_EQ(r->framesKept, 10);
	EXPECT_TRUE(checkCorpus(corpusDir()).empty());
}

TEST_F(TakeRepairTest, AudioLongerThanTheVideoIsCutToIt)
{
	// Frames 0-9 flushed; then the child dies with the audio of frame 10-12
	// already in the WAV (its header is current after every write), but not
	// the frames' rows.
	recordAndDie(corpusDir(), 13, 10);
	Result<Corpus> c = Corpus::open(corpusDir());
	ASSERT_TRUE(c);
	Result<TakeRepair> r = repairPartialTake(*c, "cut");
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->framesKept, 10);
	EXPECT_EQ(r->audioFramesFound, 13 * kSamplesPerFrame);
	EXPECT_EQ(r->audioFramesKept, 10 * kSamplesPerFrame);
	EXPECT_TRUE(checkCorpus(corpusDir()).empty());
}

TEST_F(TakeRepairTest, ATakeKilledBeforeItsFirstFlushIsRemoved)
{
	recordAndDie(corpusDir(), 3, 100); // never flushed
	Result<Corpus> c = Corpus::open(corpusDir());
	ASSERT_TRUE(c);
	Result<TakeRepair> r = repairPartialTake(*c, "cut");
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_TRUE(r->removed);
	EXPECT_EQ(r->framesKept, 0);
	EXPECT_FALSE(fs::exists(c->partialTakeDir("cut")));
	EXPECT_FALSE(fs::exists(c->takeDir("cut")));
	EXPECT_TRUE(checkCorpus(corpusDir()).empty());
}

TEST_F(TakeRepairTest, FrameTimesWithoutWholeFramesLeaveThePartialTake)
{
	recordAndDie(corpusDir(), 10, 5);
	Result<Corpus> c = Corpus::open(corpusDir());
	ASSERT_TRUE(c);
	fs::resize_file(c->partialTakeDir("cut") / corpus_file::kVideo, 100);
	Result<TakeRepair> r = repairPartialTake(*c, "cut");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("not one whole frame"), std::string::npos)
	        << r.error().message();
	EXPECT_NE(r.error().message().find(".cut.partial"), std::string::npos);
	EXPECT_TRUE(fs::exists(c->partialTakeDir("cut") / corpus_file::kVideo));
	EXPECT_TRUE(c->info().takes.empty());
}

TEST_F(TakeRepairTest, AnUnreadableTakeJsonLeavesThePartialTake)
{
	recordAndDie(corpusDir(), 10, 5);
	Result<Corpus> c = Corpus::open(corpusDir());
	ASSERT_TRUE(c);
	std::ofstream(c->partialTakeDir("cut") / corpus_file::kTakeJson) << "{ not json";
	Result<TakeRepair> r = repairPartialTake(*c, "cut");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("take.json"), std::string::npos) << r.error().message();
	EXPECT_TRUE(fs::exists(c->partialTakeDir("cut") / corpus_file::kVideo));
}

// Killed between the rename that commits a take and the rewrite of
// corpus.json that lists it: the folder is whole, and listing it finishes it.
TEST_F(TakeRepairTest, ACommittedTakeTheCorpusDoesNotListYetIsFound)
{
	SyntheticSpec spec;
	spec.frames = 5;
	TempDir other;
	Corpus source = test::makeSyntheticCorpus(other, spec, "done");
	Result<Corpus> c = Corpus::open(corpusDir());
	ASSERT_TRUE(c);
	EXPECT_TRUE(unlistedTakes(*c).empty());
	fs::rename(source.takeDir("done"), c->takeDir("done"));
	// Neither a partial folder nor a take without a complete take.json counts.
	fs::create_directories(c->takeDir("half"));
	Result<Corpus> reopened = Corpus::open(corpusDir());
	ASSERT_TRUE(reopened);
	EXPECT_EQ(unlistedTakes(*reopened), std::vector<std::string>{ "done" });
	ASSERT_TRUE(reopened->registerTake("done"));
	EXPECT_TRUE(unlistedTakes(*reopened).empty());
}

// Killed between the partial folder's making and its take.json: nothing was
// recorded into it, and it is removed. With frame times in it (which cannot
// happen without a take.json first), the data would stay.
TEST_F(TakeRepairTest, APartialFolderWithoutItsTakeJsonYetIsRemoved)
{
	Result<Corpus> c = Corpus::open(corpusDir());
	ASSERT_TRUE(c);
	fs::create_directories(c->partialTakeDir("early"));
	Result<TakeRepair> r = repairPartialTake(*c, "early");
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_TRUE(r->removed);
	EXPECT_FALSE(fs::exists(c->partialTakeDir("early")));

	fs::create_directories(c->partialTakeDir("odd"));
	std::ofstream(c->partialTakeDir("odd") / "frames.csv")
	        << "frame,timestamp_ns\n0,5000000000\n";
	r = repairPartialTake(*c, "odd");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("take.json"), std::string::npos) << r.error().message();
	EXPECT_TRUE(fs::exists(c->partialTakeDir("odd") / "frames.csv"));
}

} // namespace
} // namespace th
