#include "live/live_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <future>
#include <limits>
#include <numbers>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "capture/frame_decoder.h"
#include "live/slot_pool.h"
#include "platform/bounded_queue.h"
#include "platform/clock.h"
#include "platform/log.h"
#include "tracking/async_face_detector.h"
#include "tracking/landmark_predictor.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(LivePipeline)

LiveSink::~LiveSink() = default;

const char *liveStateName(LiveState state)
{
	switch (state) {
	case LiveState::Starting:
		return "starting";
	case LiveState::Running:
		return "running";
	case LiveState::SourceLost:
		return "camera lost, reopening";
	case LiveState::Ended:
		return "source ended, finishing";
	case LiveState::Stopping:
		return "stopping";
	case LiveState::Failed:
		return "source failed";
	}
	return "unknown";
}

namespace {

// A frame on its way from the capture stage to the render stage.
struct LiveFrame {
	Frame frame;           // the decoded image and the source's time stamp
	CapturedFrame grabbed; // as delivered, until decoded (grabbing sources)
	int64_t captureNs = 0; // CLOCK_MONOTONIC
	double seconds = 0;    // source time since its first frame
	TrackedFace face;
};

using FrameRef = SlotRef<LiveFrame>;
using OutputRef = SlotRef<OutputFrame>;
using AudioRef = SlotRef<AudioBlock>;

// Bilinear scaling of a BGR image into a view of the same size every frame,
// with the source positions and weights computed once per size: cv::resize
// allocates working buffers on every call, and this runs on every frame.
class FrameScaler
{
public:
	void scale(const cv::Mat &src, cv::Mat &dst)
	{
		if (src.size() != from_ || dst.size() != to_)
			prepare(src.size(), dst.size());
		for (int y = 0; y < dst.rows; ++y) {
			const uint8_t *r0 = src.ptr<uint8_t>(y0_[static_cast<size_t>(y)]);
			const uint8_t *r1 = src.ptr<uint8_t>(y0_[static_cast<size_t>(y)] + 1);
			const float wy = wy_[static_cast<size_t>(y)];
			uint8_t *o = dst.ptr<uint8_t>(y);
			for (int x = 0; x < dst.cols; ++x) {
				const int a = 3 * x0_[static_cast<size_t>(x)];
				const float wx = wx_[static_cast<size_t>(x)];
				for (int c = 0; c < 3; ++c) {
					const float top =
					        r0[a + c] +
					        wx * static_cast<float>(r0[a + 3 + c] - r0[a + c]);
					const float bottom =
					        r1[a + c] +
					        wx * static_cast<float>(r1[a + 3 + c] - r1[a + c]);
					o[3 * x + c] = static_cast<uint8_t>(
					        std::lround(top + wy * (bottom - top)));
				}
			}
		}
	}

private:
	// Pixel centres aligned; the last source pixel pairs with itself.
	static void axis(int from, int to, std::vector<int> &i0, std::vector<float> &w)
	{
		i0.resize(static_cast<size_t>(to));
		w.resize(static_cast<size_t>(to));
		for (int i = 0; i < to; ++i) {
			const double p = std::clamp((i + 0.5) * from / to - 0.5, 0.0, from - 1.0);
			const int k = std::min(static_cast<int>(p), std::max(0, from - 2));
			i0[static_cast<size_t>(i)] = from > 1 ? k : 0;
			w[static_cast<size_t>(i)] = from > 1 ? static_cast<float>(p - k) : 0.0f;
		}
	}
	void prepare(cv::Size from, cv::Size to)
	{
		from_ = from;
		to_ = to;
		axis(from.width, to.width, x0_, wx_);
		axis(from.height, to.height, y0_, wy_);
		// A one-pixel-wide (or -high) source: the "next" pixel is itself.
		if (from.width == 1)
			std::fill(wx_.begin(), wx_.end(), 0.0f);
		if (from.height == 1)
			std::fill(wy_.begin(), wy_.end(), 0.0f);
	}

	cv::Size from_, to_;
	std::vector<int> x0_, y0_;
	std::vector<float> wx_, wy_;
};

// A window of stage times behind a lock (stages write, the status reads).
struct TimeWindow {
	explicit TimeWindow(size_t n) : window(n) {}
	void add(int64_t ns)
	{
		std::lock_guard lock(mutex);
		window.add(ns);
	}
	LatencyPercentiles get()
	{
		std::lock_guard lock(mutex);
		return window.percentiles();
	}
	std::mutex mutex;
	LatencyWindow window;
};

} // namespace

struct SinkStage {
	SinkStage(std::unique_ptr<LiveSink> s, size_t queue, size_t audioQueue, QueuePolicy policy)
	        : sink(std::move(s)), video(queue, policy)
	{
		if (sink->wantsAudio())
			audio = std::make_unique<BoundedQueue<AudioRef>>(audioQueue,
			                                                 QueuePolicy::Lossless);
	}

	void fail(const Error &e)
	{
		std::lock_guard lock(mutex);
		if (!failed.exchange(true)) {
			error = e.message();
			TH_LOG(LivePipeline, Error) << sink->name() << ": " << error;
		}
	}

	std::unique_ptr<LiveSink> sink;
	BoundedQueue<OutputRef> video;
	std::unique_ptr<BoundedQueue<AudioRef>> audio;
	std::thread thread;
	std::atomic<uint64_t> frames{ 0 };
	std::atomic<bool> failed{ false };
	mutable std::mutex mutex;
	std::string error;
};

struct LivePipeline::Impl {
	// A driver's faces reach the renderer without loss: they come at the
	// audio's pace but in a burst at the end (the last lag's worth), and the
	// driver's own queue is where falling behind is counted.
	Impl(const FaceModel &m, std::unique_ptr<FrameSource> v, std::unique_ptr<FaceDriver> f,
	     std::unique_ptr<AudioSource> a, const LiveOptions &o,
	     std::function<std::unique_ptr<FaceDetector>()> d)
	        : model(m), video(std::move(v)), audio(std::move(a)), options(o),
	          makeDetector(std::move(d)), driver(std::move(f)),
	          toDecode(o.stageQueue, videoPolicy()), toTrack(o.stageQueue, videoPolicy()),
	          toRender(o.stageQueue, driver ? QueuePolicy::Lossless : videoPolicy()),
	          decodeTimes(512), trackTimes(512), renderTimes(512)
	{}

	QueuePolicy videoPolicy() const
	{
		return options.dropFrames ? QueuePolicy::NewestWins : QueuePolicy::Lossless;
	}
	// A free slot; without dropping, waits for one (until stop()).
	template <typename T>
	SlotRef<T> acquire(SlotPool<T> &pool)
	{
		SlotRef<T> slot = pool.tryAcquire();
		while (!slot && !options.dropFrames && !stopping)
			slot = pool.acquireUntil(std::chrono::steady_clock::now() +
			                         std::chrono::milliseconds(100));
		return slot;
	}
	// A capture fault: true to carry on (a timeout, a bad frame, a device
	// reopened), false to end the capture (the source failed or stop()).
	bool carryOn(const Error &e);
	void captureLoop();
	void driveLoop();
	void decodeLoop();
	void trackLoop();
	void renderLoop();
	void audioLoop();
	void sinkLoop(SinkStage &stage);
	// Called on a lost device: reopens until it works or stop(). False when
	// the source cannot be reopened (its error recorded).
	bool recover(const Error &lost);
	void sourceFailed(const Error &e);
	void compose(const OutputFrame &tracked, const cv::Mat &camera, const cv::Mat &avatar,
	             FrameScaler &scaler, cv::Mat &out) const;
	void finishedThread();

	const FaceModel &model;
	std::unique_ptr<FrameSource> video;
	std::unique_ptr<AudioSource> audio;
	LiveOptions options;
	std::function<std::unique_ptr<FaceDetector>()> makeDetector;
	TrackListener *trackListener = nullptr;
	std::unique_ptr<FaceDriver> driver; // instead of video, when driven

	// The pools come before everything that holds references into them (the
	// sinks' queues, the stage queues), so they are destroyed last.
	std::unique_ptr<SlotPool<LiveFrame>> frames;
	std::unique_ptr<SlotPool<OutputFrame>> outputs;
	std::unique_ptr<SlotPool<AudioBlock>> audioBlocks;
	std::vector<std::unique_ptr<SinkStage>> sinks;
	BoundedQueue<FrameRef> toDecode, toTrack, toRender;

	std::thread captureThread, decodeThread, trackThread, renderThread, audioThread,
	        driveThread;
	std::atomic<int> running{ 0 };
	bool started = false;

	LiveStats stats;
	std::atomic<LiveState> state{ LiveState::Starting };
	std::atomic<bool> stopping{ false };
	// The source time stamp just past the last video frame, once the video
	// ended: the audio is read up to it.
	std::atomic<int64_t> videoEndNs{ std::numeric_limits<int64_t>::max() };
	std::atomic<uint64_t> poolDrops{ 0 }, corruptFrames{ 0 };

	mutable std::mutex mutex; // guards what follows
	std::condition_variable renderStarted;
	bool renderReady = false;
	std::optional<Error> renderError;
	std::optional<Error> sourceError;
	std::string renderer;
	cv::Size outputSize;

	TimeWindow decodeTimes, trackTimes, renderTimes;
};

TrackListener::~TrackListener() = default;

LivePipeline::LivePipeline(std::unique_ptr<Impl> impl) : impl_(std::move(impl))
{}

void LivePipeline::setTrackListener(TrackListener *listener)
{
	impl_->trackListener = listener;
}

Result<std::unique_ptr<LivePipeline>>
LivePipeline::create(const FaceModel &model, std::unique_ptr<FrameSource> video,
                     std::unique_ptr<AudioSource> audio,
                     std::vector<std::unique_ptr<LiveSink>> sinks, const LiveOptions &options,
                     std::function<std::unique_ptr<FaceDetector>()> makeDetector)
{
	if (!video)
		return Error{ ErrorCode::InvalidArgument, "live: no video source" };
	return make(model, std::move(video), nullptr, std::move(audio), std::move(sinks), options,
	            std::move(makeDetector));
}

Result<std::unique_ptr<LivePipeline>>
LivePipeline::createDriven(const FaceModel &model, std::unique_ptr<FaceDriver> driver,
                           std::unique_ptr<AudioSource> audio,
                           std::vector<std::unique_ptr<LiveSink>> sinks, const LiveOptions &options)
{
	if (!driver)
		return Error{ ErrorCode::InvalidArgument, "live: no face driver" };
	if (!audio)
		return Error{ ErrorCode::InvalidArgument,
			      "live: " + driver->describe() + " needs an audio source (--audio)" };
	if (options.layout != LiveLayout::Avatar)
		return Error{ ErrorCode::InvalidArgument, "live: side by side needs a camera; " +
			                                          driver->describe() +
			                                          " drives the avatar alone" };
	return make(model, nullptr, std::move(driver), std::move(audio), std::move(sinks), options,
	            {});
}

Result<std::unique_ptr<LivePipeline>>
LivePipeline::make(const FaceModel &model, std::unique_ptr<FrameSource> video,
                   std::unique_ptr<FaceDriver> driver, std::unique_ptr<AudioSource> audio,
                   std::vector<std::unique_ptr<LiveSink>> sinks, const LiveOptions &options,
                   std::function<std::unique_ptr<FaceDetector>()> makeDetector)
{
	if (options.stageQueue == 0 || options.sinkQueue == 0 || options.audioQueue == 0)
		return Error{ ErrorCode::InvalidArgument,
			      "live: a queue needs room for one value" };
	if (model.shape().numPoints() != 68)
		TH_LOG(LivePipeline, Info) << "the model has " << model.shape().numPoints()
		                           << " landmarks, not the 68 iBUG points: no blendshapes";
	auto impl = std::make_unique<Impl>(model, std::move(video), std::move(driver),
	                                   std::move(audio), options, std::move(makeDetector));
	for (std::unique_ptr<LiveSink> &s : sinks) {
		if (!s)
			continue;
		if (s->wantsAudio() && !impl->audio)
			TH_LOG(LivePipeline, Info)
			        << s->name() << ": no audio source, no sound track";
		impl->sinks.push_back(std::make_unique<SinkStage>(
		        std::move(s), options.sinkQueue, options.audioQueue, impl->videoPolicy()));
	}

	const Eigen::Index ns = model.shape().numParams();
	const Eigen::Index na = model.appearance().numParams();
	const int points = model.shape().numPoints();
	auto makeFace = [&](TrackedFace &f) {
		f.landmarks = ShapeVector::Zero(2 * points);
		f.encoding.bs = Eigen::VectorXd::Zero(ns);
		f.encoding.ba = Eigen::VectorXd::Zero(na);
	};
	// Every stage holds one frame, every queue up to its capacity, and one
	// more lets the capture stage fill a slot while the rest are full.
	// Every image is made now, at the size it will have, and written: a slot
	// first used later in the run must not allocate then, nor take its pages
	// then. The free lists hand back the slot freed last, so a slot deep in a
	// pool is first used at the first backlog that deep, perhaps minutes in;
	// an image only created would come in then as page faults on the hot
	// path and as a step in resident memory (0.9 MiB a 640x480 frame).
	const FrameFormat format = impl->video ? impl->video->format() : FrameFormat{};
	const cv::Size outSize = outputSizeFor(options, format);
	impl->frames = std::make_unique<SlotPool<LiveFrame>>(
	        3 * options.stageQueue + 5, [&](LiveFrame &f) {
		        makeFace(f.face);
		        if (format.width > 0 && format.height > 0)
			        f.frame.image =
			                cv::Mat::zeros(format.height, format.width, CV_8UC3);
	        });
	impl->outputs = std::make_unique<SlotPool<OutputFrame>>(
	        impl->sinks.size() * (options.sinkQueue + 1) + 2, [&](OutputFrame &f) {
		        makeFace(f.face);
		        f.image = cv::Mat::zeros(outSize, CV_8UC3);
	        });
	if (impl->audio) {
		const size_t samples =
		        static_cast<size_t>(std::max(1, impl->audio->format().sampleRate *
		                                                options.audioBlockMs / 1000) *
		                            std::max(1, impl->audio->format().channels));
		impl->audioBlocks = std::make_unique<SlotPool<AudioBlock>>(
		        options.audioQueue + 4, [&](AudioBlock &b) {
			        b.samples.assign(samples, 0);
			        b.samples.clear();
		        });
	}
	return std::unique_ptr<LivePipeline>(new LivePipeline(std::move(impl)));
}

LivePipeline::~LivePipeline()
{
	stop();
	(void)wait();
}

Status LivePipeline::start()
{
	Impl &p = *impl_;
	if (p.started)
		return Error{ ErrorCode::InvalidArgument, "live: already started" };
	p.started = true;
	// The renderer first: without it there is nothing to show, and its
	// errors (no EGL, a bad avatar) should leave nothing else running.
	p.running = 1;
	p.renderThread = std::thread([&p] { p.renderLoop(); });
	{
		std::unique_lock lock(p.mutex);
		p.renderStarted.wait(lock, [&p] { return p.renderReady || p.renderError; });
		if (p.renderError) {
			Error e = *p.renderError;
			lock.unlock();
			p.toRender.close();
			p.renderThread.join();
			p.state = LiveState::Failed;
			return e;
		}
	}
	if (p.driver)
		if (Status s = p.driver->start(p.audio->format()); !s) {
			p.toRender.close();
			p.renderThread.join();
			p.state = LiveState::Failed;
			return s;
		}
	for (auto &s : p.sinks) {
		++p.running;
		SinkStage *stage = s.get();
		s->thread = std::thread([&p, stage] { p.sinkLoop(*stage); });
	}
	if (p.driver) {
		p.running += 2; // drive and audio
		p.audioThread = std::thread([&p] { p.audioLoop(); });
		p.state = LiveState::Running;
		p.driveThread = std::thread([&p] { p.driveLoop(); });
		return {};
	}
	p.running += 2; // track and capture
	p.trackThread = std::thread([&p] { p.trackLoop(); });
	if (p.video->grabs()) {
		++p.running;
		p.decodeThread = std::thread([&p] { p.decodeLoop(); });
	}
	if (p.audio) {
		++p.running;
		p.audioThread = std::thread([&p] { p.audioLoop(); });
	}
	p.state = LiveState::Running;
	p.captureThread = std::thread([&p] { p.captureLoop(); });
	return {};
}

void LivePipeline::stop()
{
	Impl &p = *impl_;
	if (p.stopping.exchange(true))
		return;
	if (p.state == LiveState::Running || p.state == LiveState::SourceLost)
		p.state = LiveState::Stopping;
	// A driver is not interrupted: the audio ending ends it, once it has
	// given the faces of the audio it heard.
	if (p.video)
		p.video->interrupt();
	if (p.audio)
		p.audio->interrupt();
}

bool LivePipeline::done() const
{
	return impl_->started && impl_->running.load() == 0;
}

Status LivePipeline::wait()
{
	Impl &p = *impl_;
	for (std::thread *t : { &p.captureThread, &p.driveThread, &p.decodeThread, &p.trackThread,
	                        &p.renderThread, &p.audioThread })
		if (t->joinable())
			t->join();
	for (auto &s : p.sinks)
		if (s->thread.joinable())
			s->thread.join();
	std::lock_guard lock(p.mutex);
	if (p.sourceError)
		return *p.sourceError;
	return {};
}

LiveState LivePipeline::state() const
{
	return impl_->state.load();
}

LiveStats &LivePipeline::stats()
{
	return impl_->stats;
}

std::vector<SinkReport> LivePipeline::sinks() const
{
	std::vector<SinkReport> out;
	for (const auto &s : impl_->sinks) {
		SinkReport r;
		r.name = s->sink->name();
		r.frames = s->frames.load();
		r.dropped = s->video.dropped();
		r.faults = s->sink->faults();
		std::lock_guard lock(s->mutex);
		r.failed = s->failed.load();
		r.error = s->error;
		out.push_back(std::move(r));
	}
	return out;
}

StageTimes LivePipeline::stageTimes()
{
	return { impl_->decodeTimes.get(), impl_->trackTimes.get(), impl_->renderTimes.get() };
}

uint64_t LivePipeline::dropped() const
{
	const Impl &p = *impl_;
	uint64_t n = p.toDecode.dropped() + p.toTrack.dropped() + p.toRender.dropped() +
	             p.poolDrops.load() + (p.driver ? p.driver->dropped() : 0);
	for (const auto &s : p.sinks)
		n += s->video.dropped();
	return n;
}

uint64_t LivePipeline::corrupt() const
{
	return impl_->corruptFrames.load();
}

std::string LivePipeline::glRenderer() const
{
	std::lock_guard lock(impl_->mutex);
	return impl_->renderer;
}

cv::Size LivePipeline::outputSize() const
{
	std::lock_guard lock(impl_->mutex);
	return impl_->outputSize;
}

cv::Size LivePipeline::outputSizeFor(const LiveOptions &options, const FrameFormat &format)
{
	cv::Size size(options.avatar.render.width, options.avatar.render.height);
	if (options.layout == LiveLayout::SideBySide) {
		const double aspect = format.width > 0 && format.height > 0
		                              ? static_cast<double>(format.width) / format.height
		                              : 4.0 / 3.0;
		size.width += 2 * static_cast<int>(std::lround(size.height * aspect / 2));
	}
	return size;
}

void LivePipeline::Impl::finishedThread()
{
	--running;
}

void LivePipeline::Impl::sourceFailed(const Error &e)
{
	TH_LOG(LivePipeline, Error) << e.message();
	std::lock_guard lock(mutex);
	if (!sourceError)
		sourceError = e;
	state = LiveState::Failed;
}

bool LivePipeline::Impl::recover(const Error &lost)
{
	TH_LOG(LivePipeline, Warning) << lost.message() << "; reopening";
	state = LiveState::SourceLost;
	while (!stopping) {
		Status s = video->reopen(options.reopenTimeoutMs);
		if (s) {
			TH_LOG(LivePipeline, Info) << video->uri() << ": reopened";
			if (!stopping)
				state = LiveState::Running;
			return true;
		}
		if (s.error().code() == ErrorCode::Unsupported) {
			sourceFailed(lost);
			return false;
		}
	}
	return false;
}

bool LivePipeline::Impl::carryOn(const Error &e)
{
	switch (e.code()) {
	case ErrorCode::Timeout:
		return true;
	case ErrorCode::Transient:
		++corruptFrames;
		return true;
	case ErrorCode::DeviceLost:
		return recover(e);
	default:
		sourceFailed(e);
		return false;
	}
}

void LivePipeline::Impl::captureLoop()
{
	const bool grabs = video->grabs();
	Frame spare; // read into when every slot is taken (the frame is then dropped)
	int64_t firstNs = std::numeric_limits<int64_t>::min();
	int64_t lastNs = 0;
	const double fps = video->format().fps > 0 ? video->format().fps : 25;
	while (!stopping) {
		FrameRef slot = acquire(*frames);
		if (!slot)
			++poolDrops;
		int64_t timestamp = 0;
		FrameClock clock = FrameClock::Media;
		if (grabs) {
			// A short deadline, so a stop is seen even when the device is silent.
			Result<CapturedFrame> g = video->grab(200);
			if (!g) {
				if (carryOn(g.error()))
					continue;
				break;
			}
			stats.frameIn();
			if (!slot)
				continue;
			timestamp = g->timestampNs;
			clock = g->clock;
			slot->frame.timestampNs = g->timestampNs;
			slot->frame.index = g->index;
			slot->frame.sequence = g->sequence;
			slot->frame.clock = g->clock;
			slot->grabbed = std::move(*g);
		} else {
			Frame &f = slot ? slot->frame : spare;
			Result<bool> r = video->read(f);
			if (!r) {
				if (carryOn(r.error()))
					continue;
				break;
			}
			if (!*r)
				break;
			stats.frameIn();
			if (!slot)
				continue;
			timestamp = f.timestampNs;
			clock = f.clock;
		}
		// Latency counts from the device's own capture time where there is one;
		// a replayed file's frame is "captured" when the replay releases it.
		slot->captureNs = clock == FrameClock::Monotonic ? timestamp : monotonicNs();
		if (firstNs == std::numeric_limits<int64_t>::min())
			firstNs = timestamp;
		slot->seconds = static_cast<double>(timestamp - firstNs) * 1e-9;
		lastNs = timestamp;
		(grabs ? toDecode : toTrack).push(std::move(slot));
	}
	if (state == LiveState::Running)
		state = LiveState::Ended;
	videoEndNs = lastNs + static_cast<int64_t>(1e9 / fps);
	if (audio)
		audio->interrupt();
	(grabs ? toDecode : toTrack).close();
	finishedThread();
}

void LivePipeline::Impl::driveLoop()
{
	// Only for a 68-point model; otherwise the blendshapes stay at zero.
	Result<BlendshapeEstimator> blend = BlendshapeEstimator::fromShapeModel(model.shape());
	const ShapeModel &shape = model.shape();
	const SimilarityTransform pose = model.meanPose();
	DrivenFace d;
	d.bs = Eigen::VectorXd::Zero(shape.numParams());
	d.ba = Eigen::VectorXd::Zero(model.appearance().numParams());
	ShapeVector local = shape.mean();
	for (;;) {
		Result<bool> r = driver->next(d, 200);
		if (!r) {
			if (r.error().code() == ErrorCode::Timeout)
				continue;
			// The driver failed for good: nothing more to show, so the
			// audio stops too and the sinks finish.
			sourceFailed(r.error());
			stopping = true;
			audio->interrupt();
			break;
		}
		if (!*r)
			break;
		stats.frameIn();
		FrameRef slot = acquire(*frames);
		if (!slot) {
			++poolDrops;
			continue;
		}
		const int64_t t0 = monotonicNs();
		TrackedFace &face = slot->face;
		face.encoding.pose = pose;
		face.encoding.bs = d.bs;
		face.encoding.ba = d.ba;
		// The synthesised shape under the mean pose, for the sinks that
		// send landmarks or blendshapes.
		local.noalias() = shape.mean() + shape.components() * d.bs;
		pose.apply(local.data(), face.landmarks.data(), shape.numPoints());
		if (!blend || !blend->estimate(face.landmarks, face.blendshapes))
			face.blendshapes = {};
		face.confidence = 1;
		face.found = true;
		face.liveWeight = 1;
		slot->frame.index = d.index;
		slot->frame.timestampNs = d.timestampNs;
		slot->captureNs = d.captureNs;
		slot->seconds = d.seconds;
		trackTimes.add(monotonicNs() - t0);
		toRender.push(std::move(slot));
	}
	if (state == LiveState::Running)
		state = LiveState::Ended;
	toRender.close();
	finishedThread();
}

void LivePipeline::Impl::decodeLoop()
{
	FrameDecoder decoder;
	FrameRef slot;
	for (;;) {
		const QueueStatus q = toDecode.popFor(slot, std::chrono::seconds(1));
		if (q == QueueStatus::Closed)
			break;
		if (q != QueueStatus::Ok)
			continue;
		const int64_t t0 = monotonicNs();
		Status d = decoder.decode(slot->grabbed, slot->frame.image);
		// The device buffer goes back to the driver now, not when the slot does.
		slot->grabbed = {};
		decodeTimes.add(monotonicNs() - t0);
		if (!d) {
			++corruptFrames;
			TH_LOG(LivePipeline, Debug) << video->uri() << ": " << d.error().message();
			slot.reset();
			continue;
		}
		toTrack.push(std::move(slot));
	}
	toTrack.close();
	finishedThread();
}

void LivePipeline::Impl::trackLoop()
{
	std::unique_ptr<FaceDetector> detector;
	if (makeDetector && model.boxPrior())
		detector = std::make_unique<AsyncFaceDetector>(makeDetector);
	// dlib's landmark predictor as a restart, when asked for: loaded on a
	// thread of its own (about half a second), and used from the first frame
	// after it is ready, so that starting does not wait for it.
	std::future<Result<std::shared_ptr<const LandmarkPredictor>>> predictor;
	if (detector && options.tracker.predictorRestart && model.predictorMapping())
		predictor =
		        std::async(std::launch::async, [] { return LandmarkPredictor::shared(); });
	FaceTracker tracker(model, std::move(detector), options.tracker);
	// Only for a 68-point model; otherwise the blendshapes stay at zero.
	Result<BlendshapeEstimator> blend = BlendshapeEstimator::fromShapeModel(model.shape());
	const Eigen::Index ns = model.shape().numParams();
	const Eigen::Index na = model.appearance().numParams();
	// b_s, b_a and the blendshapes, eased together.
	std::vector<double> eased(static_cast<size_t>(ns + na + kNumBlendshapes), 0.0);
	FaceEasing easing(eased, options.easing);
	OneEuroFilter poseFilter(4, options.poseFilter);
	OneEuroFilter shapeFilter(static_cast<size_t>(ns), options.shapeFilter);
	std::array<double, 4> poseValues{};
	SimilarityTransform heldPose = model.meanPose();
	std::vector<float> scratch;
	FrameRef slot;
	for (;;) {
		const QueueStatus q = toTrack.popFor(slot, std::chrono::seconds(1));
		if (q == QueueStatus::Closed)
			break;
		if (q != QueueStatus::Ok)
			continue;
		const int64_t t0 = monotonicNs();
		if (predictor.valid() &&
		    predictor.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
			Result<std::shared_ptr<const LandmarkPredictor>> p = predictor.get();
			if (p) {
				tracker.setPredictor(std::move(*p));
				TH_LOG(LivePipeline, Info) << "dlib's landmark predictor is ready: "
				                              "lost fits restart from it too";
			} else {
				TH_LOG(LivePipeline, Warning)
				        << p.error().message()
				        << ": restarting from the face detector alone";
			}
		}
		const cv::Mat &image = slot->frame.image;
		TrackedFace &face = slot->face;
		const TrackResult &r = tracker.track(image);
		face.landmarks = r.shape;
		face.confidence = r.confidence;
		face.found = r.confidence >= options.tracker.minConfidence;
		FaceEncoding &e = face.encoding;
		// A lost fit is encoded only for a listener: it keeps every frame, as
		// `track` does (the codebook leaves the unsure ones out itself).
		if (face.found || trackListener)
			model.encode(image, r.shape, e, scratch);
		if (trackListener)
			trackListener->tracked({ slot->frame.timestampNs, slot->frame.index,
			                         r.confidence, face.found, &r.shape, &e });
		if (face.found) {
			if (!blend || !blend->estimate(r.shape, face.blendshapes))
				face.blendshapes = {};
			if (options.smooth) {
				poseValues = { e.pose.scale(), e.pose.angle(), e.pose.tx,
					       e.pose.ty };
				poseFilter.filter(poseValues, slot->seconds);
				e.pose = SimilarityTransform::fromScaleAngle(
				        poseValues[0], poseValues[1], poseValues[2], poseValues[3]);
				shapeFilter.filter(
				        std::span<double>(e.bs.data(), static_cast<size_t>(ns)),
				        slot->seconds);
			}
			heldPose = e.pose;
		} else {
			stats.faceLost();
			e.pose = heldPose;
			poseFilter.reset();
			shapeFilter.reset();
		}
		std::copy_n(e.bs.data(), ns, eased.begin());
		std::copy_n(e.ba.data(), na, eased.begin() + ns);
		std::copy_n(face.blendshapes.value.begin(), kNumBlendshapes,
		            eased.begin() + ns + na);
		easing.update(eased, face.found, slot->seconds);
		std::copy_n(eased.begin(), ns, e.bs.data());
		std::copy_n(eased.begin() + ns, na, e.ba.data());
		for (int k = 0; k < kNumBlendshapes; ++k)
			face.blendshapes.value[static_cast<size_t>(k)] = static_cast<float>(
			        std::clamp(eased[static_cast<size_t>(ns + na + k)], 0.0, 1.0));
		face.liveWeight = easing.weight();
		trackTimes.add(monotonicNs() - t0);
		toRender.push(std::move(slot));
	}
	toRender.close();
	finishedThread();
}

void LivePipeline::Impl::compose(const OutputFrame &tracked, const cv::Mat &camera,
                                 const cv::Mat &avatar, FrameScaler &scaler, cv::Mat &out) const
{
	// The camera scaled to the avatar's height on the left, the avatar on the
	// right, both written into views of `out`.
	const int h = avatar.rows;
	const int camW = out.cols - avatar.cols;
	cv::Mat left = out(cv::Rect(0, 0, camW, h));
	scaler.scale(camera, left);
	const double sx = static_cast<double>(camW) / camera.cols;
	const double sy = static_cast<double>(h) / camera.rows;
	const ShapeVector &s = tracked.face.landmarks;
	const cv::Scalar colour =
	        tracked.face.found ? cv::Scalar(80, 220, 80) : cv::Scalar(60, 60, 230);
	auto point = [&](int i) {
		return cv::Point(static_cast<int>(std::lround(s[2 * i] * sx)),
		                 static_cast<int>(std::lround(s[2 * i + 1] * sy)));
	};
	for (const Triangulation::Triangle &t : model.warp().triangulation().triangles())
		for (int k = 0; k < 3; ++k)
			cv::line(left, point(t[static_cast<size_t>(k)]),
			         point(t[static_cast<size_t>((k + 1) % 3)]), colour, 1,
			         cv::LINE_AA);
	avatar.copyTo(out(cv::Rect(camW, 0, avatar.cols, h)));
}

void LivePipeline::Impl::renderLoop()
{
	// The EGL context belongs to this thread: made, used and destroyed here.
	Result<std::unique_ptr<AvatarVideo>> made = AvatarVideo::create(model, options.avatar);
	const cv::Size size = outputSizeFor(options, video ? video->format() : FrameFormat{});
	{
		std::lock_guard lock(mutex);
		if (!made) {
			renderError = made.error();
		} else {
			renderReady = true;
			renderer = (*made)->glRenderer();
			outputSize = size;
		}
	}
	renderStarted.notify_all();
	if (!made) {
		finishedThread();
		return;
	}
	AvatarVideo &avatar = **made;
	cv::Mat texture, avatarImage;
	std::vector<float> scratch;
	FrameScaler scaler;
	const double meanAngle = model.meanPose().angle();
	FrameRef slot;
	for (;;) {
		const QueueStatus q = toRender.popFor(slot, std::chrono::seconds(1));
		if (q == QueueStatus::Closed)
			break;
		if (q != QueueStatus::Ok)
			continue;
		OutputRef out = acquire(*outputs);
		if (!out) {
			++poolDrops;
			slot.reset();
			continue;
		}
		const int64_t t0 = monotonicNs();
		const TrackedFace &face = slot->face;
		model.shapeNormalisedImage(face.encoding.ba, texture, scratch);
		const glm::mat4 pose = avatar.trackedPose(face.encoding.pose);
		const bool alone = options.layout == LiveLayout::Avatar;
		if (!alone)
			out->image.create(size, CV_8UC3);
		Status s = avatar.render(face.encoding.bs, texture, pose,
		                         alone ? out->image : avatarImage);
		if (!s) {
			// A frame the renderer refused is reported and skipped; the next
			// may render (the GL state is made afresh per frame).
			TH_LOG(LivePipeline, Error) << "render: " << s.error().message();
			continue;
		}
		OutputFrame &o = *out;
		o.face.landmarks = face.landmarks;
		o.face.encoding.pose = face.encoding.pose;
		o.face.encoding.bs = face.encoding.bs;
		o.face.encoding.ba = face.encoding.ba;
		o.face.blendshapes = face.blendshapes;
		o.face.confidence = face.confidence;
		o.face.found = face.found;
		o.face.liveWeight = face.liveWeight;
		o.index = slot->frame.index;
		o.captureNs = slot->captureNs;
		o.timestampNs = slot->frame.timestampNs;
		o.seconds = slot->seconds;
		o.poseAngle = std::remainder(face.encoding.pose.angle() - meanAngle,
		                             2 * std::numbers::pi);
		if (!alone)
			compose(o, slot->frame.image, avatarImage, scaler, o.image);
		slot.reset();
		o.renderedNs = monotonicNs();
		renderTimes.add(o.renderedNs - t0);
		stats.frameOut(o.renderedNs - o.captureNs, o.face.confidence);
		for (auto &stage : sinks)
			if (!stage->failed)
				stage->video.push(OutputRef(out));
		out.reset();
		uint64_t dropped = toDecode.dropped() + toTrack.dropped() + toRender.dropped() +
		                   poolDrops.load();
		for (const auto &stage : sinks)
			dropped += stage->video.dropped();
		stats.setDropped(dropped);
	}
	for (auto &stage : sinks)
		stage->video.close();
	finishedThread();
}

void LivePipeline::Impl::audioLoop()
{
	const AudioFormat format = audio->format();
	const size_t blockFrames =
	        static_cast<size_t>(std::max(1, format.sampleRate * options.audioBlockMs / 1000));
	int64_t videoEndSeenNs = 0;
	for (;;) {
		// Waits for a free block rather than lose audio (every sink drains its
		// queue, even a failed one).
		AudioRef block;
		while (!block && !stopping)
			block = audioBlocks->acquireUntil(std::chrono::steady_clock::now() +
			                                  std::chrono::milliseconds(200));
		if (!block)
			break;
		Result<bool> r = audio->readUntil(*block, blockFrames,
		                                  monotonicNs() + 200'000'000 /* 200 ms */);
		if (!r) {
			if (r.error().code() == ErrorCode::Timeout) {
				if (stopping)
					break;
				// The video ended (and interrupted the wait): the audio up to
				// its end may still be on its way (a source behind another
				// consumer, a device's last periods); after a second without
				// it, the device has no more to say.
				if (videoEndNs.load() != std::numeric_limits<int64_t>::max()) {
					const int64_t now = monotonicNs();
					if (videoEndSeenNs == 0)
						videoEndSeenNs = now;
					if (now - videoEndSeenNs > 1'000'000'000)
						break;
				}
				continue;
			}
			if (r.error().code() == ErrorCode::Transient)
				continue;
			// The video goes on without sound; the sinks say what they lack.
			TH_LOG(LivePipeline, Error) << r.error().message() << "; audio stops";
			break;
		}
		if (!*r)
			break;
		if (block->timestampNs >= videoEndNs.load())
			break;
		if (driver)
			driver->audio(*block);
		for (auto &stage : sinks)
			if (stage->audio)
				stage->audio->push(AudioRef(block));
		if (stopping)
			break;
	}
	if (driver)
		driver->audioEnded();
	for (auto &stage : sinks)
		if (stage->audio)
			stage->audio->close();
	finishedThread();
}

void LivePipeline::Impl::sinkLoop(SinkStage &stage)
{
	OutputRef frame;
	AudioRef block;
	bool videoOpen = true;
	bool audioOpen = stage.audio != nullptr;
	auto take = [this, &stage](auto &&what) {
		if (stage.failed)
			return;
		if (Status s = what(); !s) {
			stage.fail(s.error());
			stats.sinkError();
		}
	};
	while (videoOpen || audioOpen) {
		if (videoOpen) {
			const QueueStatus q = stage.video.popFor(
			        frame, audioOpen ? std::chrono::milliseconds(5)
			                         : std::chrono::milliseconds(200));
			if (q == QueueStatus::Closed) {
				videoOpen = false;
			} else if (q == QueueStatus::Ok) {
				take([&] { return stage.sink->consume(*frame); });
				++stage.frames;
				frame.reset();
			}
		}
		while (audioOpen) {
			const QueueStatus q =
			        videoOpen ? stage.audio->tryPop(block)
			                  : stage.audio->popFor(block,
			                                        std::chrono::milliseconds(200));
			if (q == QueueStatus::Closed)
				audioOpen = false;
			if (q != QueueStatus::Ok)
				break;
			take([&] { return stage.sink->consumeAudio(*block); });
			block.reset();
		}
	}
	take([&] { return stage.sink->finish(); });
	finishedThread();
}

} // namespace th
