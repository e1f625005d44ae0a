// The live pipeline on the tracking tests' procedural face: every frame tracked
// and delivered in order, the sinks finished at the end, a failing or stalled
// sink holding up no other, stop() ending a source blocked in a read, a lost
// camera reopened, audio delivered without loss, and a lost face eased to
// neutral. The scripted source hands out a frame only once the pacing sink has
// consumed the one before, so no queue ever fills and every count is exact.

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>

#include "live/live_pipeline.h"
#include "platform/clock.h"
#include "render/egl_context.h"
#include "scripted_source.h"
#include "synthetic_face.h"

namespace th {
namespace {

using test::frameParams;
using test::Gate;
using test::ScriptedSource;
using test::SourceScript;

// 16 kHz mono, 10 ms blocks numbered by their first sample, for `seconds`.
class ScriptedAudio : public AudioSource
{
public:
	explicit ScriptedAudio(double seconds) : total_(static_cast<int64_t>(seconds * 16000)) {}
	const AudioFormat &format() const override { return format_; }
	const std::string &uri() const override { return uri_; }
	Result<bool> read(AudioBlock &block, size_t maxFrames) override
	{
		if (next_ >= total_)
			return false;
		const int64_t n =
		        std::min<int64_t>(static_cast<int64_t>(maxFrames), total_ - next_);
		block.samples.resize(static_cast<size_t>(n));
		for (int64_t i = 0; i < n; ++i)
			block.samples[static_cast<size_t>(i)] =
			        static_cast<int16_t>((next_ + i) % 30000);
		block.firstFrame = next_;
		block.lostFrames = 0;
		block.timestampNs = next_ * 1'000'000'000 / 16000;
		block.clock = AudioClock::Media;
		next_ += n;
		++blocks;
		return true;
	}
	std::atomic<int64_t> blocks{ 0 };

private:
	AudioFormat format_{ 16000, 1 };
	std::string uri_ = "test:audio";
	int64_t total_;
	int64_t next_ = 0;
};

struct Recording {
	std::mutex mutex;
	std::vector<int64_t> indices;
	std::vector<bool> found;
	std::vector<double> weight;
	std::vector<double> bsNorm;
	std::vector<ShapeVector> landmarks;
	std::vector<int64_t> audioFirst;
	int64_t audioSamples = 0;
	bool audioInOrder = true;
	int finishes = 0;
	cv::Size size;
};

struct SinkScript {
	bool paces = false;  // releases the source's next frame
	int64_t failAt = -1; // consume() fails at this frame
	bool stall = false;  // the first consume() blocks until released
	bool audio = false;
};

class RecordingSink : public LiveSink
{
public:
	RecordingSink(std::string name, Recording &rec, Gate &gate, const SinkScript &script)
	        : name_(std::move(name)), rec_(rec), gate_(gate), script_(script)
	{}
	const std::string &name() const override { return name_; }
	Status consume(const OutputFrame &f) override
	{
		if (script_.stall) {
			std::unique_lock lock(mutex_);
			cv_.wait(lock, [&] { return released_; });
		}
		if (f.index == script_.failAt)
			return Error{ ErrorCode::Io, name_ + ": the disk is full" };
		{
			std::lock_guard lock(rec_.mutex);
			rec_.indices.push_back(f.index);
			rec_.found.push_back(f.face.found);
			rec_.weight.push_back(f.face.liveWeight);
			rec_.bsNorm.push_back(f.face.encoding.bs.norm());
			rec_.landmarks.push_back(f.face.landmarks);
			rec_.size = f.image.size();
		}
		if (script_.paces)
			gate_.consumed(f.index);
		return {};
	}
	bool wantsAudio() const override { return script_.audio; }
	Status consumeAudio(const AudioBlock &b) override
	{
		std::lock_guard lock(rec_.mutex);
		if (b.firstFrame != rec_.audioSamples)
			rec_.audioInOrder = false;
		for (size_t i = 0; i < b.samples.size(); ++i)
			if (b.samples[i] !=
			    static_cast<int16_t>((b.firstFrame + static_cast<int64_t>(i)) % 30000))
				rec_.audioInOrder = false;
		rec_.audioFirst.push_back(b.firstFrame);
		rec_.audioSamples += static_cast<int64_t>(b.samples.size());
		return {};
	}
	Status finish() override
	{
		std::lock_guard lock(rec_.mutex);
		++rec_.finishes;
		return {};
	}
	void release()
	{
		{
			std::lock_guard lock(mutex_);
			released_ = true;
		}
		cv_.notify_all();
	}

private:
	std::string name_;
	Recording &rec_;
	Gate &gate_;
	SinkScript script_;
	std::mutex mutex_;
	std::condition_variable cv_;
	bool released_ = false;
};

LiveOptions smallOptions()
{
	LiveOptions o;
	o.avatar.render.width = 64;
	o.avatar.render.height = 48;
	return o;
}

#define TH_EGL_OR_SKIP()                                                                           \
	do {                                                                                       \
		if (Result<std::unique_ptr<EglContext>> ctx = EglContext::create(); !ctx)          \
			GTEST_SKIP() << ctx.error().message();                                     \
	} while (0)

struct PipelineRun {
	Gate gate;
	Recording paced, other;
	ScriptedSource *source = nullptr;
	RecordingSink *otherSink = nullptr;
	std::unique_ptr<LivePipeline> pipeline;

	Status start(const SourceScript &script, const SinkScript &otherScript = {},
	             const LiveOptions &options = smallOptions(),
	             std::unique_ptr<AudioSource> audio = nullptr, bool pacedAudio = false)
	{
		auto src = std::make_unique<ScriptedSource>(gate, script);
		source = src.get();
		std::vector<std::unique_ptr<LiveSink>> sinks;
		sinks.push_back(std::make_unique<RecordingSink>(
		        "pacer", paced, gate, SinkScript{ .paces = true, .audio = pacedAudio }));
		auto o = std::make_unique<RecordingSink>("other", other, gate, otherScript);
		otherSink = o.get();
		sinks.push_back(std::move(o));
		Result<std::unique_ptr<LivePipeline>> p =
		        LivePipeline::create(test::syntheticModel(), std::move(src),
		                             std::move(audio), std::move(sinks), options);
		if (!p)
			return p.error();
		pipeline = std::move(*p);
		return pipeline->start();
	}
};

TEST(LivePipeline, TracksAndDeliversEveryFrameInOrderThenFinishesEverySink)
{
	TH_EGL_OR_SKIP();
	PipelineRun run;
	ASSERT_TRUE(run.start({ .frames = 20 }));
	ASSERT_TRUE(run.pipeline->wait());
	EXPECT_TRUE(run.pipeline->done());
	EXPECT_EQ(run.pipeline->state(), LiveState::Ended);
	ASSERT_EQ(run.paced.indices.size(), 20u);
	for (int64_t k = 0; k < 20; ++k) {
		EXPECT_EQ(run.paced.indices[static_cast<size_t>(k)], k);
		EXPECT_TRUE(run.paced.found[static_cast<size_t>(k)]) << "frame " << k;
		EXPECT_LT(test::rmsPointError(run.paced.landmarks[static_cast<size_t>(k)],
		                              test::faceLandmarks(frameParams(k))),
		          0.6)
		        << "frame " << k;
	}
	EXPECT_EQ(run.other.indices, run.paced.indices);
	EXPECT_EQ(run.paced.finishes, 1);
	EXPECT_EQ(run.other.finishes, 1);
	EXPECT_EQ(run.paced.size, cv::Size(64, 48));
	const LiveCounters c = run.pipeline->stats().counters();
	EXPECT_EQ(c.framesIn, 20u);
	EXPECT_EQ(c.framesOut, 20u);
	EXPECT_EQ(c.dropped, 0u);
	EXPECT_EQ(run.pipeline->dropped(), 0u);
	for (const SinkReport &s : run.pipeline->sinks()) {
		EXPECT_FALSE(s.failed) << s.name;
		EXPECT_EQ(s.frames, 20u) << s.name;
	}
	EXPECT_EQ(run.pipeline->stats().latency().samples, 20);
}

TEST(LivePipeline, SideBySideShowsTheCameraBesideTheAvatar)
{
	TH_EGL_OR_SKIP();
	LiveOptions o = smallOptions();
	o.layout = LiveLayout::SideBySide;
	PipelineRun run;
	ASSERT_TRUE(run.start({ .frames = 3 }, {}, o));
	ASSERT_TRUE(run.pipeline->wait());
	// The square camera image at the avatar's height, then the avatar.
	EXPECT_EQ(run.paced.size, cv::Size(48 + 64, 48));
	EXPECT_EQ(LivePipeline::outputSizeFor(o, { 160, 160, 25, "BGR3" }), cv::Size(112, 48));
}

TEST(LivePipeline, AFailingSinkIsReportedAndTheOthersGoOn)
{
	TH_EGL_OR_SKIP();
	PipelineRun run;
	ASSERT_TRUE(run.start({ .frames = 12 }, { .failAt = 3 }));
	ASSERT_TRUE(run.pipeline->wait());
	EXPECT_EQ(run.paced.indices.size(), 12u);
	EXPECT_EQ(run.other.indices.size(), 3u); // frames 0-2, then it failed
	EXPECT_EQ(run.other.finishes, 0);        // a failed sink is not asked to finish
	const std::vector<SinkReport> r = run.pipeline->sinks();
	ASSERT_EQ(r.size(), 2u);
	EXPECT_FALSE(r[0].failed);
	EXPECT_TRUE(r[1].failed);
	EXPECT_NE(r[1].error.find("the disk is full"), std::string::npos) << r[1].error;
}

TEST(LivePipeline, AStalledSinkDropsItsOwnFramesAndHoldsUpNoOther)
{
	TH_EGL_OR_SKIP();
	PipelineRun run;
	ASSERT_TRUE(run.start({ .frames = 20 }, { .stall = true }));
	// The pacing sink sees every frame and finishes (so every frame has been
	// handed to both sinks) while the other is stuck in its first.
	for (;;) {
		{
			std::lock_guard lock(run.paced.mutex);
			if (run.paced.finishes > 0)
				break;
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(5));
	}
	run.otherSink->release();
	ASSERT_TRUE(run.pipeline->wait());
	EXPECT_EQ(run.paced.indices.size(), 20u);
	const std::vector<SinkReport> r = run.pipeline->sinks();
	EXPECT_EQ(r[0].dropped, 0u);
	// Stuck in frame 0 with room for four more: the other fifteen were dropped.
	EXPECT_EQ(r[1].frames, 5u);
	EXPECT_EQ(r[1].dropped, 15u);
	EXPECT_EQ(run.pipeline->dropped(), 15u);
	EXPECT_EQ(run.other.finishes, 1);
}

TEST(LivePipeline, StopEndsASourceBlockedInAReadAndFinishesTheSinks)
{
	TH_EGL_OR_SKIP();
	PipelineRun run;
	ASSERT_TRUE(run.start({ .frames = -1 }));
	while (run.gate.count() < 5)
		std::this_thread::sleep_for(std::chrono::milliseconds(5));
	run.pipeline->stop();
	ASSERT_TRUE(run.pipeline->wait());
	EXPECT_TRUE(run.pipeline->done());
	EXPECT_EQ(run.pipeline->state(), LiveState::Stopping);
	EXPECT_GE(run.paced.indices.size(), 5u);
	EXPECT_EQ(run.paced.finishes, 1);
	EXPECT_EQ(run.other.finishes, 1);
}

TEST(LivePipeline, ALostCameraIsReopenedAndTheStreamGoesOn)
{
	TH_EGL_OR_SKIP();
	PipelineRun run;
	ASSERT_TRUE(run.start({ .frames = 12, .lostAt = 5, .reopenFailures = 2 }));
	ASSERT_TRUE(run.pipeline->wait());
	EXPECT_EQ(run.source->reopens.load(), 3);
	EXPECT_EQ(run.paced.indices.size(), 12u);
	EXPECT_EQ(run.paced.finishes, 1);
}

TEST(LivePipeline, ALostSourceThatCannotReopenEndsTheRunWithItsError)
{
	TH_EGL_OR_SKIP();
	PipelineRun run;
	ASSERT_TRUE(run.start({ .frames = 12, .lostAt = 5, .canReopen = false }));
	Status s = run.pipeline->wait();
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::DeviceLost);
	EXPECT_NE(s.error().message().find("test:scripted"), std::string::npos);
	EXPECT_EQ(run.pipeline->state(), LiveState::Failed);
	// What was captured still reached the sinks, which finished.
	EXPECT_EQ(run.paced.indices.size(), 5u);
	EXPECT_EQ(run.paced.finishes, 1);
}

TEST(LivePipeline, AudioReachesTheAudioSinksInOrderWithoutLoss)
{
	TH_EGL_OR_SKIP();
	PipelineRun run;
	auto audio = std::make_unique<ScriptedAudio>(1.0);
	ScriptedAudio *a = audio.get();
	// A small audio queue: the audio thread must wait for the sink, not drop.
	LiveOptions o = smallOptions();
	o.audioQueue = 4;
	ASSERT_TRUE(run.start({ .frames = 20 }, {}, o, std::move(audio), true));
	ASSERT_TRUE(run.pipeline->wait());
	EXPECT_TRUE(run.paced.audioInOrder);
	ASSERT_FALSE(run.paced.audioFirst.empty());
	EXPECT_EQ(run.paced.audioFirst.front(), 0);
	// Every block read reached the sink, but for one read past the video's end.
	EXPECT_GE(static_cast<int64_t>(run.paced.audioFirst.size()), a->blocks.load() - 1);
	// The video is 0.8 s: the audio covers it.
	EXPECT_GE(run.paced.audioSamples, 12800);
	// The sink without audio got none.
	EXPECT_TRUE(run.other.audioFirst.empty());
}

// Audio that arrives late, as from a recorder's tee: its first block comes
// after `delay`, and until then an interrupt ends a wait with a timeout.
class LateAudio : public ScriptedAudio
{
public:
	LateAudio(double seconds, std::chrono::milliseconds delay)
	        : ScriptedAudio(seconds), until_(std::chrono::steady_clock::now() + delay)
	{}
	Result<bool> readUntil(AudioBlock &block, size_t maxFrames, int64_t) override
	{
		std::unique_lock lock(mutex_);
		if (!wake_.wait_until(lock, until_, [this] { return interrupted_; }) ||
		    std::chrono::steady_clock::now() >= until_) {
			lock.unlock();
			return read(block, maxFrames);
		}
		interrupted_ = false;
		return Error{ ErrorCode::Timeout, "test:audio: interrupted" };
	}
	void interrupt() override
	{
		{
			std::lock_guard lock(mutex_);
			interrupted_ = true;
		}
		wake_.notify_all();
	}

private:
	std::chrono::steady_clock::time_point until_;
	std::mutex mutex_;
	std::condition_variable wake_;
	bool interrupted_ = false;
};

TEST(LivePipeline, AudioStillOnItsWayWhenTheVideoEndsReachesTheSinks)
{
	TH_EGL_OR_SKIP();
	PipelineRun run;
	// 20 frames (0.8 s) are done well before the audio's first block.
	auto audio = std::make_unique<LateAudio>(1.0, std::chrono::milliseconds(900));
	ASSERT_TRUE(run.start({ .frames = 20 }, {}, smallOptions(), std::move(audio), true));
	ASSERT_TRUE(run.pipeline->wait());
	ASSERT_EQ(run.paced.indices.size(), 20u);
	// The video is 0.8 s: the audio covers it.
	EXPECT_GE(run.paced.audioSamples, 12800);
}

TEST(LivePipeline, ALostFaceEasesTheAvatarToNeutralAndAFoundOneBack)
{
	TH_EGL_OR_SKIP();
	LiveOptions o = smallOptions();
	o.easing.easeOutSeconds = 0.2;
	o.easing.easeInSeconds = 0.12;
	PipelineRun run;
	ASSERT_TRUE(run.start({ .frames = 20, .blankFrom = 10 }, {}, o));
	ASSERT_TRUE(run.pipeline->wait());
	ASSERT_EQ(run.paced.indices.size(), 20u);
	for (size_t k = 0; k < 20; ++k)
		EXPECT_EQ(run.paced.found[k], k < 10) << "frame " << k;
	// From neutral at start to the live face within 0.12 s (3 frames)...
	EXPECT_LT(run.paced.weight[0], 1.0);
	EXPECT_DOUBLE_EQ(run.paced.weight[9], 1.0);
	// ...and down again over 0.2 s once lost, never a jump.
	for (size_t k = 10; k < 20; ++k)
		EXPECT_LE(run.paced.weight[k], run.paced.weight[k - 1]) << "frame " << k;
	EXPECT_GT(run.paced.weight[11], 0.0);
	EXPECT_DOUBLE_EQ(run.paced.weight[19], 0.0);
	EXPECT_NEAR(run.paced.bsNorm[19], 0.0, 1e-12); // the mean shape
	EXPECT_EQ(run.pipeline->stats().counters().lost, 10u);
}

TEST(LivePipeline, RefusesNoSource)
{
	Result<std::unique_ptr<LivePipeline>> p =
	        LivePipeline::create(test::syntheticModel(), nullptr, nullptr, {}, smallOptions());
	ASSERT_FALSE(p);
	EXPECT_EQ(p.error().code(), ErrorCode::InvalidArgument);
}

// A driver that makes a face for every 40 ms of audio it is given: b_s[0]
// the frame's index / 100, its time stamp the audio's at that instant. It
// fails after `failAfter` faces when that is set.
class CountingDriver : public FaceDriver
{
public:
	CountingDriver(int shapeParams, int appearanceParams, int failAfter = -1)
	        : ns_(shapeParams), na_(appearanceParams), failAfter_(failAfter)
	{}
	std::string describe() const override { return "test driver"; }
	Status start(const AudioFormat &format) override
	{
		rate_ = format.sampleRate;
		return {};
	}
	void audio(const AudioBlock &block) override
	{
		std::lock_guard lock(mutex_);
		heard_ = block.firstFrame + static_cast<int64_t>(block.samples.size());
		cv_.notify_all();
	}
	void audioEnded() override
	{
		std::lock_guard lock(mutex_);
		ended_ = true;
		cv_.notify_all();
	}
	Result<bool> next(DrivenFace &out, int timeoutMs) override
	{
		std::unique_lock lock(mutex_);
		const int64_t need = (next_ + 1) * rate_ / 25; // the end of frame next_
		cv_.wait_for(lock, std::chrono::milliseconds(timeoutMs),
		             [&] { return heard_ >= need || ended_ || stopped_; });
		if (failAfter_ >= 0 && next_ >= failAfter_)
			return Error{ ErrorCode::Device, "test driver: the recogniser died" };
		if (heard_ < need)
			return ended_ || stopped_
			               ? Result<bool>(false)
			               : Result<bool>(Error{ ErrorCode::Timeout, "later" });
		out.bs = Eigen::VectorXd::Zero(ns_);
		out.ba = Eigen::VectorXd::Zero(na_);
		out.bs[0] = static_cast<double>(next_) / 100;
		out.index = next_;
		out.seconds = static_cast<double>(next_) / 25;
		out.timestampNs = next_ * 40'000'000;
		out.captureNs = monotonicNs();
		++next_;
		return true;
	}
	void interrupt() override
	{
		std::lock_guard lock(mutex_);
		stopped_ = true;
		cv_.notify_all();
	}

private:
	int ns_, na_, failAfter_;
	int64_t rate_ = 16000;
	std::mutex mutex_;
	std::condition_variable cv_;
	int64_t heard_ = 0, next_ = 0;
	bool ended_ = false, stopped_ = false;
};

struct DrivenRun {
	Gate gate;
	Recording rec;
	std::unique_ptr<LivePipeline> pipeline;

	Status start(std::unique_ptr<FaceDriver> driver, std::unique_ptr<AudioSource> audio)
	{
		std::vector<std::unique_ptr<LiveSink>> sinks;
		sinks.push_back(std::make_unique<RecordingSink>("recorder", rec, gate,
		                                                SinkScript{ .audio = true }));
		LiveOptions o = smallOptions();
		o.dropFrames = false;
		Result<std::unique_ptr<LivePipeline>> p =
		        LivePipeline::createDriven(test::syntheticModel(), std::move(driver),
		                                   std::move(audio), std::move(sinks), o);
		if (!p)
			return p.error();
		pipeline = std::move(*p);
		return pipeline->start();
	}
};

TEST(LivePipeline, ADriversFacesReachTheSinksInOrderAndTheAudioEndsTheRun)
{
	TH_EGL_OR_SKIP();
	const FaceModel &model = test::syntheticModel();
	DrivenRun run;
	ASSERT_TRUE(run.start(std::make_unique<CountingDriver>(model.shape().numParams(),
	                                                       model.appearance().numParams()),
	                      std::make_unique<ScriptedAudio>(1.0)));
	ASSERT_TRUE(run.pipeline->wait());
	EXPECT_EQ(run.pipeline->state(), LiveState::Ended);
	// A face for every 40 ms of the second of audio, in order, with the
	// driver's parameters, under the model's mean pose; every sample too.
	ASSERT_EQ(run.rec.indices.size(), 25u);
	for (size_t k = 0; k < 25; ++k) {
		EXPECT_EQ(run.rec.indices[k], static_cast<int64_t>(k));
		EXPECT_NEAR(run.rec.bsNorm[k], static_cast<double>(k) / 100, 1e-12);
		EXPECT_TRUE(run.rec.found[k]);
	}
	// The landmarks are the driven shape: the mean's at b_s = 0.
	const ShapeVector mean = model.meanPose().apply(model.shape().mean());
	EXPECT_LT((run.rec.landmarks[0] - mean).cwiseAbs().maxCoeff(), 1e-9);
	EXPECT_GT((run.rec.landmarks[24] - mean).cwiseAbs().maxCoeff(), 1e-3);
	EXPECT_TRUE(run.rec.audioInOrder);
	EXPECT_EQ(run.rec.audioSamples, 16000);
	EXPECT_EQ(run.rec.finishes, 1);
}

TEST(LivePipeline, AFailingDriverEndsTheRunWithItsErrorThoughTheAudioGoesOn)
{
	TH_EGL_OR_SKIP();
	const FaceModel &model = test::syntheticModel();
	DrivenRun run;
	// An hour of audio: only the driver's failure can end this run soon.
	ASSERT_TRUE(run.start(std::make_unique<CountingDriver>(model.shape().numParams(),
	                                                       model.appearance().numParams(), 5),
	                      std::make_unique<ScriptedAudio>(3600.0)));
	Status ended = run.pipeline->wait();
	ASSERT_FALSE(ended);
	EXPECT_NE(ended.error().message().find("the recogniser died"), std::string::npos);
	EXPECT_EQ(run.pipeline->state(), LiveState::Failed);
	EXPECT_EQ(run.rec.indices.size(), 5u);
	EXPECT_EQ(run.rec.finishes, 1);
}

TEST(LivePipeline, ADrivenAvatarNeedsAudioAndShowsTheAvatarAlone)
{
	const FaceModel &model = test::syntheticModel();
	auto driver = [&] {
		return std::make_unique<CountingDriver>(model.shape().numParams(),
		                                        model.appearance().numParams());
	};
	Result<std::unique_ptr<LivePipeline>> p =
	        LivePipeline::createDriven(model, driver(), nullptr, {}, smallOptions());
	ASSERT_FALSE(p);
	EXPECT_NE(p.error().message().find("--audio"), std::string::npos);
	LiveOptions o = smallOptions();
	o.layout = LiveLayout::SideBySide;
	p = LivePipeline::createDriven(model, driver(), std::make_unique<ScriptedAudio>(1.0), {},
	                               o);
	ASSERT_FALSE(p);
	EXPECT_NE(p.error().message().find("side by side"), std::string::npos);
}

} // namespace
} // namespace th
