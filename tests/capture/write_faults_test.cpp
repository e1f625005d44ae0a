// Recording onto a full disk: the take being recorded fails with an
// error that names the file and the fault, what was captured before the fault
// stays in the take's .partial folder, and the corpus and its other takes are
// untouched.

#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "capture/corpus.h"
#include "capture/corpus_check.h"
#include "capture/source_factory.h"
#include "capture/take_recorder.h"
#include "capture/take_repair.h"
#include "limited_child.h"
#include "synthetic_take.h"
#include "write_faults.h"

namespace th {
namespace {

using test::ChildOutcome;
using test::fileSizeLimit;
using test::runLimited;

// Records take `id` until `frames` frames or the first fault, then commits.
Status record(Corpus &corpus, const std::string &id, int frames)
{
	TakeInfo info;
	info.id = id;
	info.transcript = "a take on a full disk";
	info.source = "test";
	test::SyntheticSpec spec;
	auto w = TakeWriter::begin(corpus, info);
	if (!w)
		return w.error();
	const std::vector<int16_t> audio(160, 100); // 20 ms at 8 kHz a frame
	for (int i = 0; i < frames; i++) {
		if (Status s =
		            (*w)->writeFrame(test::syntheticImage(i), test::frameTimeNs(spec, i));
		    !s)
			return s;
		if (Status s = (*w)->writeAudio(audio); !s)
			return s;
	}
	return (*w)->commit();
}

TEST(TakeWriterFaults, AFullDiskWhileRecordingKeepsWhatWasCaptured)
{
	test::TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	const auto before = test::snapshotFolder(corpus.dir());
	const std::string fault = std::strerror(EFBIG);

	// Each frame is a JPEG of about 1 KB: the video fills 20 KB after 20 or so.
	const ChildOutcome out =
	        runLimited(fileSizeLimit(20000), [&] { return record(corpus, "t2", 200); });
	ASSERT_TRUE(out.failedCleanly()) << out.describe();
	EXPECT_NE(out.message.find(corpus.partialTakeDir("t2").string()), std::string::npos)
	        << out.message;
	EXPECT_NE(out.message.find(fault), std::string::npos) << out.message;

	// The take was not registered nor renamed into place; the corpus and t1 are as they were.
	EXPECT_FALSE(fs::exists(corpus.takeDir("t2")));
	auto after = test::snapshotFolder(corpus.dir());
	std::map<std::string, std::string> partial;
	for (auto it = after.begin(); it != after.end();) {
		if (it->first.rfind("takes/.t2.partial", 0) == 0) {
			partial.insert(*it);
			it = after.erase(it);
		} else {
			++it;
		}
	}
	EXPECT_EQ(after, before);
	// What was captured before the disk filled is kept, for `corpus repair`.
	ASSERT_TRUE(partial.count("takes/.t2.partial/video.avi")) << "no video in the partial take";
	EXPECT_GT(partial["takes/.t2.partial/video.avi"].size(), 10000u);
	ASSERT_TRUE(partial.count("takes/.t2.partial/audio.wav")) << "no audio in the partial take";
	EXPECT_GT(partial["takes/.t2.partial/audio.wav"].size(), 44u);

	// With room, the same recording commits.
	fs::remove_all(corpus.partialTakeDir("t2"));
	const ChildOutcome ok = runLimited(fileSizeLimit(uint64_t{ 1 } << 24),
	                                   [&] { return record(corpus, "t2", 30); });
	EXPECT_TRUE(ok.ok()) << ok.describe();
	EXPECT_TRUE(fs::is_directory(corpus.takeDir("t2")));
}

// The recorder on a full disk: the take ends with what fit and says so; it is
// repaired at once to the frames whose every file was written, and committed.
TEST(TakeRecorderFaults, AFullDiskEndsTheTakeWithWhatFitAndSaysSo)
{
	test::TempDir dir;
	test::SyntheticSpec spec;
	spec.frames = 200;
	Corpus source = test::makeSyntheticCorpus(dir, spec, "src");
	Result<Corpus> made = Corpus::create(dir / "rec", test::syntheticCorpusInfo(spec));
	ASSERT_TRUE(made);
	Corpus &rec = *made;
	// The child reports the take's result as its message: "committed N: why".
	const ChildOutcome out = runLimited(fileSizeLimit(20000), [&]() -> Status {
		const std::string uri = takeUri(source.dir(), "src");
		auto video = openFrameSource(uri);
		auto audio = openAudioSource(uri);
		if (!video || !audio)
			return Error{ ErrorCode::Internal, "cannot open the source" };
		auto r = TakeRecorder::create(rec, std::move(*video), std::move(*audio));
		if (!r)
			return r.error();
		TakeInfo info;
		info.id = "full";
		info.transcript = "a take on a full disk";
		if (Status s = (*r)->beginTake(info); !s)
			return s;
		if (Status s = (*r)->start(); !s)
			return s;
		for (int i = 0; i < 1000; i++) {
			if (std::optional<TakeResult> t = (*r)->takeEnded())
				return Error{ ErrorCode::Io,
					      std::string(t->committed ? "committed " : "kept ") +
					              std::to_string(t->frames) + ": " + t->error };
			std::this_thread::sleep_for(std::chrono::milliseconds(10));
		}
		return Error{ ErrorCode::Internal, "the take did not end" };
	});
	ASSERT_TRUE(out.failedCleanly()) << out.describe();
	EXPECT_EQ(out.message.rfind("committed ", 0), 0u) << out.message;
	EXPECT_NE(out.message.find(std::strerror(EFBIG)), std::string::npos) << out.message;
	Result<Corpus> after = Corpus::open(rec.dir());
	ASSERT_TRUE(after);
	ASSERT_EQ(after->info().takes, std::vector<std::string>{ "full" });
	Result<TakeInfo> take = after->readTake("full");
	ASSERT_TRUE(take);
	EXPECT_GT(take->frameCount, 10);
	EXPECT_LT(take->frameCount, 200);
	EXPECT_NE(out.message.find("committed " + std::to_string(take->frameCount) + ":"),
	          std::string::npos)
	        << out.message;
	EXPECT_FALSE(fs::exists(rec.partialTakeDir("full")));
	EXPECT_TRUE(checkCorpus(rec.dir()).empty());
}

TEST(CorpusFaults, RegisteringATakeOnAFullDiskChangesNothing)
{
	test::TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	// A second take's folder, as a recorder leaves it before registering: t1's
	// files under t2's name.
	fs::copy(corpus.takeDir("t1"), corpus.takeDir("t2"));
	std::string json = test::readText(corpus.takeDir("t2") / "take.json");
	const size_t id = json.find("\"id\": \"t1\"");
	ASSERT_NE(id, std::string::npos) << json;
	json.replace(id, 11, "\"id\": \"t2\"");
	test::writeText(corpus.takeDir("t2") / "take.json", json);
	const auto before = test::snapshotFolder(corpus.dir());
	const std::string fault = std::strerror(EFBIG);
	for (uint64_t limit : { uint64_t{ 0 }, uint64_t{ 64 } }) {
		SCOPED_TRACE("writes limited to " + std::to_string(limit) + " bytes");
		const ChildOutcome out =
		        runLimited(fileSizeLimit(limit), [&] { return corpus.registerTake("t2"); });
		ASSERT_TRUE(out.failedCleanly()) << out.describe();
		EXPECT_NE(out.message.find((corpus.dir() / "corpus.json").string()),
		          std::string::npos)
		        << out.message;
		EXPECT_NE(out.message.find(fault), std::string::npos) << out.message;
		EXPECT_EQ(test::snapshotFolder(corpus.dir()), before);
	}
}

} // namespace
} // namespace th
