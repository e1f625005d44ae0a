// live_latency: the live pipeline (capture, track, render, sinks on their own
// threads) on a take replayed at a given frame rate, with the avatar at 640x480
// on EGL (llvmpipe here). Per rate: glass-to-glass latency (the frame's capture
// time to the moment it is handed to the sinks) p50/p95/p99, per-stage times,
// drops, and resident memory before and after. The highest rate with no drop is
// reported at the end. --soak-minutes replays at the first rate for that long
// and reports the resident memory's growth after warm-up.
//
// --codebook measures the speech-driven avatar instead (live --drive speech):
// the take's sound replayed in a loop at its real rate, the phone recogniser
// and the incremental synthesiser at each --lags value, the avatar rendered
// at 640x480. Latency then runs from the capture of the audio of a frame's
// instant (the replay releases a block when its last sample is due, so a
// sample was "captured" that much before its block came) to the frame's
// hand-over to the sinks; it includes the lag by design, so beside it stands its baseline, the lag
// itself, and the excess over it (the target: p99 within the lag plus 40 ms).
//
//   talkinghead train --corpus fixtures/corpus --count 12 --out /tmp/model
//   live_latency --model /tmp/model --take fixtures/corpus/s0002 --rates 25,30,40,50
//   live_latency --model /tmp/model --take fixtures/corpus/s0002 --codebook CB
//           --lags 100,250,500 --seconds 20

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include "capture/source_factory.h"
#include "live/live_pipeline.h"
#include "live/mp4_sink.h"
#include "live/speech_driver.h"
#include "platform/clock.h"
#include "platform/wav.h"
#include "synth/codebook.h"
#include "tracking/face_detector.h"

namespace th {
namespace {

double residentMiB()
{
	std::ifstream statm("/proc/self/statm");
	long pages = 0, resident = 0;
	statm >> pages >> resident;
	return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) /
	       (1024.0 * 1024.0);
}

// Resident memory by kind (/proc/self/status): anonymous (what the process
// allocated and wrote) and file-backed (code and mapped files, which come in
// as a code path first runs and which the kernel may drop and read again).
// A leak shows in the first; the second moves with what has been executed.
struct Resident {
	double anonMiB = 0, fileMiB = 0;
};
Resident residentByKind()
{
	std::ifstream status("/proc/self/status");
	Resident r;
	std::string key;
	double kb = 0;
	while (status >> key) {
		if (key == "RssAnon:" && status >> kb)
			r.anonMiB = kb / 1024.0;
		else if (key == "RssFile:" && status >> kb)
			r.fileMiB = kb / 1024.0;
		status.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
	}
	return r;
}

// A take's frames, decoded once, served in a loop at `fps` in real time, as a
// camera at that rate would deliver them.
class LoopedSource : public FrameSource
{
public:
	LoopedSource(std::vector<cv::Mat> frames, double fps, int64_t count)
	        : frames_(std::move(frames)), count_(count)
	{
		format_ = { frames_.front().cols, frames_.front().rows, fps, "BGR3" };
	}
	const FrameFormat &format() const override { return format_; }
	const std::string &uri() const override { return uri_; }
	Result<bool> read(Frame &frame) override
	{
		if (next_ >= count_)
			return false;
		if (next_ == 0)
			startNs_ = monotonicNs();
		const int64_t due = startNs_ + static_cast<int64_t>(static_cast<double>(next_) /
		                                                    format_.fps * 1e9);
		std::this_thread::sleep_for(
		        std::chrono::nanoseconds(std::max<int64_t>(0, due - monotonicNs())));
		frames_[static_cast<size_t>(next_) % frames_.size()].copyTo(frame.image);
		frame.index = next_;
		frame.timestampNs = due - startNs_;
		frame.clock = FrameClock::Media;
		++next_;
		return true;
	}

private:
	std::vector<cv::Mat> frames_;
	FrameFormat format_;
	std::string uri_ = "bench:looped";
	int64_t count_;
	int64_t next_ = 0;
	int64_t startNs_ = 0;
};

// A clip served in a loop for `seconds`, each block released when its last
// sample is due in real time, as a microphone delivers it.
class LoopedAudio : public AudioSource
{
public:
	LoopedAudio(AudioClip clip, double seconds)
	        : clip_(std::move(clip)), total_(static_cast<int64_t>(seconds * clip_.sampleRate))
	{
		format_ = { clip_.sampleRate, clip_.channels };
	}
	const AudioFormat &format() const override { return format_; }
	const std::string &uri() const override { return uri_; }
	Result<bool> read(AudioBlock &block, size_t maxFrames) override
	{
		if (next_ >= total_)
			return false;
		if (next_ == 0)
			startNs_ = monotonicNs();
		const int64_t n =
		        std::min<int64_t>(static_cast<int64_t>(maxFrames), total_ - next_);
		const int64_t due = startNs_ + (next_ + n) * 1'000'000'000 /
		                                       static_cast<int64_t>(clip_.sampleRate);
		std::this_thread::sleep_for(
		        std::chrono::nanoseconds(std::max<int64_t>(0, due - monotonicNs())));
		const size_t ch = static_cast<size_t>(clip_.channels);
		const int64_t length = static_cast<int64_t>(clip_.frames());
		block.samples.resize(static_cast<size_t>(n) * ch);
		for (int64_t i = 0; i < n; ++i)
			for (size_t c = 0; c < ch; ++c)
				block.samples[static_cast<size_t>(i) * ch + c] =
				        clip_.samples[static_cast<size_t>((next_ + i) % length) *
				                              ch +
				                      c];
		block.firstFrame = next_;
		block.timestampNs = next_ * 1'000'000'000 / clip_.sampleRate;
		block.lostFrames = 0;
		block.clock = AudioClock::Media;
		next_ += n;
		return true;
	}

private:
	AudioClip clip_;
	AudioFormat format_;
	std::string uri_ = "bench:looped-audio";
	int64_t total_;
	int64_t next_ = 0;
	int64_t startNs_ = 0;
};

// Measures at the sink: the time from each frame's capture to its hand-over
// here, and the frames that never arrived (gaps in the source's indices), both
// after a warm-up (the renderer's first frames, the detector being built).
class MeasuringSink : public LiveSink
{
public:
	// Room for every frame, made and touched now: in a soak its pages
	// would otherwise come in as the run goes, and count as growth.
	MeasuringSink(int64_t warmUp, int64_t frames)
	        : warmUp_(warmUp), latencies_(static_cast<size_t>(std::max<int64_t>(1, frames)), 0)
	{}
	const std::string &name() const override { return name_; }
	Status consume(const OutputFrame &f) override
	{
		if (f.index >= warmUp_ && received_ < latencies_.size()) {
			latencies_[received_++] = monotonicNs() - f.captureNs;
			if (last_ >= warmUp_)
				missed_ += f.index - last_ - 1;
			else
				missed_ += f.index - warmUp_;
		}
		last_ = f.index;
		return {};
	}
	// Percentiles by nearest rank.
	LatencyPercentiles latency() const
	{
		LatencyWindow w(std::max<size_t>(1, received_));
		for (size_t i = 0; i < received_; ++i)
			w.add(latencies_[i]);
		return w.percentiles();
	}
	int64_t missed() const { return missed_; }
	int64_t received() const { return static_cast<int64_t>(received_); }

private:
	std::string name_ = "measure";
	int64_t warmUp_;
	int64_t last_ = -1;
	int64_t missed_ = 0;
	std::vector<int64_t> latencies_;
	size_t received_ = 0;
};

struct RunResult {
	double fps = 0;
	uint64_t in = 0, out = 0, dropped = 0;
	uint64_t droppedAll = 0; // warm-up included
	LatencyPercentiles latency;
	StageTimes stages;
	double rssBefore = 0, rssAfter = 0;
	std::vector<double> rssPerMinute;
	std::vector<Resident> byKindPerMinute;
};

// The figures of a run that ended.
void finishRun(LivePipeline &p, const MeasuringSink &measure, int64_t warmUp, RunResult &r)
{
	// Before the percentiles below make their window.
	r.rssAfter = residentMiB();
	const LiveCounters c = p.stats().counters();
	// After the warm-up second: what reached the sink, and what did not.
	r.in = c.framesIn - static_cast<uint64_t>(std::min<int64_t>(warmUp, c.framesIn));
	r.out = static_cast<uint64_t>(measure.received());
	r.dropped = static_cast<uint64_t>(measure.missed());
	r.droppedAll = p.dropped();
	r.latency = measure.latency();
	r.stages = p.stageTimes();
}

Result<RunResult> runAt(const FaceModel &model, const std::vector<cv::Mat> &frames, double fps,
                        double seconds, const std::string &mp4, bool sampleRss)
{
	RunResult r;
	r.fps = fps;
	r.rssBefore = residentMiB();
	LiveOptions o;
	o.avatar.render.width = 640;
	o.avatar.render.height = 480;
	auto source =
	        std::make_unique<LoopedSource>(frames, fps, static_cast<int64_t>(seconds * fps));
	const int64_t count = static_cast<int64_t>(seconds * fps);
	const int64_t warmUp = static_cast<int64_t>(fps); // one second
	auto measuring = std::make_unique<MeasuringSink>(warmUp, count);
	MeasuringSink &measure = *measuring;
	std::vector<std::unique_ptr<LiveSink>> sinks;
	sinks.push_back(std::move(measuring));
	if (!mp4.empty()) {
		Result<std::unique_ptr<Mp4Sink>> s = Mp4Sink::open(
		        mp4, LivePipeline::outputSizeFor(o, source->format()), fps, {});
		if (!s)
			return s.error();
		sinks.push_back(std::move(*s));
	}
	Result<std::unique_ptr<LivePipeline>> p =
	        LivePipeline::create(model, std::move(source), nullptr, std::move(sinks), o, [] {
		        return std::unique_ptr<FaceDetector>(DlibFaceDetector::create(0));
	        });
	if (!p)
		return p.error();
	if (Status s = (*p)->start(); !s)
		return s.error();
	int64_t nextSample = monotonicNs() + 60'000'000'000;
	while (!(*p)->done()) {
		std::this_thread::sleep_for(std::chrono::milliseconds(100));
		if (sampleRss && monotonicNs() >= nextSample) {
			r.rssPerMinute.push_back(residentMiB());
			r.byKindPerMinute.push_back(residentByKind());
			std::printf("  minute %zu: resident %.2f MiB (anonymous %.2f, file-backed "
			            "%.2f)\n",
			            r.rssPerMinute.size(), r.rssPerMinute.back(),
			            r.byKindPerMinute.back().anonMiB,
			            r.byKindPerMinute.back().fileMiB);
			std::fflush(stdout);
			nextSample += 60'000'000'000;
		}
	}
	if (Status s = (*p)->wait(); !s)
		return s.error();
	finishRun(**p, measure, warmUp, r);
	return r;
}

// The speech-driven pipeline at one lag: the clip looped for `seconds`.
Result<RunResult> runSpeech(const FaceModel &model, const Codebook &codebook, const AudioClip &clip,
                            double lagSeconds, double seconds, const std::string &acousticModel)
{
	RunResult r;
	r.fps = codebook.fps() > 0 ? codebook.fps() : 25;
	r.rssBefore = residentMiB();
	LiveOptions o;
	o.avatar.render.width = 640;
	o.avatar.render.height = 480;
	SpeechDriverOptions so;
	so.synthesis.lagSeconds = lagSeconds;
	if (!acousticModel.empty())
		so.recognizer.modelDir = acousticModel;
	Result<std::unique_ptr<SpeechDriver>> driver = SpeechDriver::create(codebook, model, so);
	if (!driver)
		return driver.error();
	const int64_t count = static_cast<int64_t>(seconds * r.fps);
	const int64_t warmUp = static_cast<int64_t>(r.fps); // one second
	auto measuring = std::make_unique<MeasuringSink>(warmUp, count);
	MeasuringSink &measure = *measuring;
	std::vector<std::unique_ptr<LiveSink>> sinks;
	sinks.push_back(std::move(measuring));
	Result<std::unique_ptr<LivePipeline>> p = LivePipeline::createDriven(
	        model, std::move(*driver), std::make_unique<LoopedAudio>(clip, seconds),
	        std::move(sinks), o);
	if (!p)
		return p.error();
	if (Status s = (*p)->start(); !s)
		return s.error();
	if (Status s = (*p)->wait(); !s)
		return s.error();
	finishRun(**p, measure, warmUp, r);
	return r;
}

int runSpeechBench(const FaceModel &model, const std::string &codebookPath, const std::string &take,
                   const std::vector<double> &lagsMs, double seconds,
                   const std::string &acousticModel)
{
	Result<Codebook> codebook = Codebook::load(codebookPath);
	if (!codebook) {
		std::fprintf(stderr, "live_latency: %s\n", codebook.error().message().c_str());
		return 1;
	}
	Result<AudioClip> clip = readWav(fs::path(take) / "audio.wav");
	if (!clip) {
		// CORPUS/ID names the take; its folder is CORPUS/takes/ID.
		const fs::path t(take);
		clip = readWav(t.parent_path() / "takes" / t.filename() / "audio.wav");
	}
	if (!clip || clip->frames() == 0) {
		std::fprintf(stderr, "live_latency: %s: no sound to replay\n", take.c_str());
		return 1;
	}
	std::printf("speech drive: %s's sound (%.2f s, %d Hz) looped, %zu-take codebook, "
	            "avatar 640x480, %g s per lag, acoustic model %s\n",
	            take.c_str(), static_cast<double>(clip->frames()) / clip->sampleRate,
	            clip->sampleRate, codebook->takes().size(), seconds,
	            acousticModel.empty() ? "Debian's en-us" : acousticModel.c_str());
	std::printf("after a 1 s warm-up (drops in brackets: warm-up included); latency from the "
	            "capture of a frame's instant of sound to the sink\n");
	std::printf("%6s %6s %6s %9s | %7s %7s %7s | %13s | %13s | %9s\n", "lag ms", "in", "out",
	            "drops", "p50 ms", "p95 ms", "p99 ms", "p99 - lag ms", "render p50/99",
	            "RSS MiB");
	for (double lag : lagsMs) {
		Result<RunResult> r =
		        runSpeech(model, *codebook, *clip, lag / 1000.0, seconds, acousticModel);
		if (!r) {
			std::fprintf(stderr, "live_latency: %s\n", r.error().message().c_str());
			return 1;
		}
		std::printf("%6.0f %6llu %6llu %4llu (%2llu) | %7.1f %7.1f %7.1f | %13.1f | %6.1f "
		            "%6.1f | %4.0f>%4.0f\n",
		            lag, static_cast<unsigned long long>(r->in),
		            static_cast<unsigned long long>(r->out),
		            static_cast<unsigned long long>(r->dropped),
		            static_cast<unsigned long long>(r->droppedAll), r->latency.p50Ms,
		            r->latency.p95Ms, r->latency.p99Ms, r->latency.p99Ms - lag,
		            r->stages.render.p50Ms, r->stages.render.p99Ms, r->rssBefore,
		            r->rssAfter);
		std::fflush(stdout);
	}
	return 0;
}

int run(int argc, char **argv)
{
	CLI::App app{ "The live pipeline's latency and drops on a replayed take" };
	std::string modelPath, take, mp4;
	std::vector<double> rates{ 25, 30, 40, 50 };
	double seconds = 20, soakMinutes = 0;
	app.add_option("--model", modelPath, "Face model")->required();
	app.add_option("--take", take, "A take (CORPUS/ID) whose frames are replayed")->required();
	app.add_option("--rates", rates, "Replay rates (fps)")->delimiter(',');
	app.add_option("--seconds", seconds, "Seconds per rate");
	app.add_option("--mp4", mp4, "Also encode an MP4 here (the encoder's CPU counts)");
	app.add_option("--soak-minutes", soakMinutes,
	               "Replay at the first rate this long; report resident memory growth");
	std::string codebook;
	std::vector<double> lags{ 100, 250, 500 };
	app.add_option("--codebook", codebook,
	               "Measure the speech drive instead: the take's sound, this codebook");
	app.add_option("--lags", lags, "With --codebook: the lags (ms)")->delimiter(',');
	std::string acousticModel;
	app.add_option("--acoustic-model", acousticModel,
	               "With --codebook: the recogniser's acoustic model (adapt-recogniser's)");
	CLI11_PARSE(app, argc, argv);

	if (!acousticModel.empty() && codebook.empty()) {
		std::fprintf(stderr, "live_latency: --acoustic-model goes with --codebook\n");
		return 2;
	}
	Result<FaceModel> model = FaceModel::load(modelPath);
	if (!model) {
		std::fprintf(stderr, "live_latency: %s\n", model.error().message().c_str());
		return 1;
	}
	if (!codebook.empty())
		return runSpeechBench(*model, codebook, take, lags, seconds, acousticModel);
	Result<std::unique_ptr<FrameSource>> src = openFrameSource("take:" + take);
	if (!src) {
		std::fprintf(stderr, "live_latency: %s\n", src.error().message().c_str());
		return 1;
	}
	std::vector<cv::Mat> frames;
	Frame f;
	for (;;) {
		Result<bool> got = (*src)->read(f);
		if (!got || !*got)
			break;
		frames.push_back(f.image.clone());
	}
	if (frames.empty()) {
		std::fprintf(stderr, "live_latency: %s has no frames\n", take.c_str());
		return 1;
	}
	std::printf("%zu frames of %dx%d, avatar 640x480, %g s per rate%s\n", frames.size(),
	            frames.front().cols, frames.front().rows, seconds,
	            mp4.empty() ? "" : ", with the MP4 encoder");
	std::printf("after a 1 s warm-up (drops in brackets: warm-up included); latency from "
	            "capture to the sink\n");
	std::printf("%6s %6s %6s %9s | %7s %7s %7s | %13s %13s | %9s\n", "fps", "in", "out",
	            "drops", "p50 ms", "p95 ms", "p99 ms", "track p50/99", "render p50/99",
	            "RSS MiB");
	double best = 0;
	for (double fps : rates) {
		Result<RunResult> r = runAt(*model, frames, fps, seconds, mp4, false);
		if (!r) {
			std::fprintf(stderr, "live_latency: %s\n", r.error().message().c_str());
			return 1;
		}
		std::printf(
		        "%6.0f %6llu %6llu %4llu (%2llu) | %7.1f %7.1f %7.1f | %6.1f %6.1f %6.1f "
		        "%6.1f | %4.0f>%4.0f\n",
		        fps, static_cast<unsigned long long>(r->in),
		        static_cast<unsigned long long>(r->out),
		        static_cast<unsigned long long>(r->dropped),
		        static_cast<unsigned long long>(r->droppedAll), r->latency.p50Ms,
		        r->latency.p95Ms, r->latency.p99Ms, r->stages.track.p50Ms,
		        r->stages.track.p99Ms, r->stages.render.p50Ms, r->stages.render.p99Ms,
		        r->rssBefore, r->rssAfter);
		std::fflush(stdout);
		if (r->dropped == 0)
			best = std::max(best, fps);
	}
	std::printf("highest rate with no drop: %g fps\n", best);
	if (soakMinutes > 0) {
		std::printf("soak: %g minutes at %g fps\n", soakMinutes, rates.front());
		Result<RunResult> r =
		        runAt(*model, frames, rates.front(), soakMinutes * 60, mp4, true);
		if (!r) {
			std::fprintf(stderr, "live_latency: %s\n", r.error().message().c_str());
			return 1;
		}
		// The growth is read while running, at the last minute against the
		// first: after the pipeline has ended its buffers are freed, and a
		// reading then would flatter the figure.
		if (r->rssPerMinute.size() >= 2) {
			const double first = r->rssPerMinute.front();
			const double highest =
			        *std::max_element(r->rssPerMinute.begin(), r->rssPerMinute.end());
			std::printf("resident memory at minute 1 %.2f MiB, at the last minute %.2f "
			            "MiB: "
			            "growth %.3f MiB (highest %.3f MiB above minute 1; after the "
			            "pipeline ended %.2f MiB); drops %llu, p99 %.1f ms\n",
			            first, r->rssPerMinute.back(), r->rssPerMinute.back() - first,
			            highest - first, r->rssAfter,
			            static_cast<unsigned long long>(r->dropped), r->latency.p99Ms);
			const Resident &a = r->byKindPerMinute.front(),
			               &b = r->byKindPerMinute.back();
			std::printf(
			        "of which anonymous %.3f MiB (%.2f to %.2f), file-backed %.3f MiB "
			        "(%.2f to %.2f)\n",
			        b.anonMiB - a.anonMiB, a.anonMiB, b.anonMiB, b.fileMiB - a.fileMiB,
			        a.fileMiB, b.fileMiB);
		}
	}
	return 0;
}

} // namespace
} // namespace th

int main(int argc, char **argv)
{
	return th::run(argc, argv);
}
