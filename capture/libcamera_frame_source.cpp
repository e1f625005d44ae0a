#include "capture/libcamera_frame_source.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <span>

#include <libcamera/libcamera.h>
#include <opencv2/imgproc.hpp>
#include <sys/mman.h>

#include "capture/mjpeg_decoder.h"
#include "capture/source_factory.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(libcamera)

namespace {

namespace lc = libcamera;

constexpr uint32_t fourcc(char a, char b, char c, char d)
{
	return static_cast<uint32_t>(static_cast<unsigned char>(a)) |
	       static_cast<uint32_t>(static_cast<unsigned char>(b)) << 8 |
	       static_cast<uint32_t>(static_cast<unsigned char>(c)) << 16 |
	       static_cast<uint32_t>(static_cast<unsigned char>(d)) << 24;
}

// Ours, in order of preference: compressed frames are what a recorder keeps
// and the cheapest to move; then the packed and the planar 4:2:0 forms.
struct FormatName {
	const char *name;
	uint32_t fourcc;
};
constexpr FormatName kFormats[] = {
	{ "MJPG", fourcc('M', 'J', 'P', 'G') },
	{ "YUYV", fourcc('Y', 'U', 'Y', 'V') },
	{ "NV12", fourcc('N', 'V', '1', '2') },
};

std::string formatList()
{
	std::string out;
	for (const FormatName &f : kFormats)
		out += (out.empty() ? "" : ", ") + std::string(f.name);
	return out;
}

// libcamera allows one CameraManager per process: every source and listing
// shares it while any of them lives.
Result<std::shared_ptr<lc::CameraManager>> cameraManager()
{
	static std::mutex mutex;
	static std::weak_ptr<lc::CameraManager> shared;
	std::lock_guard<std::mutex> lock(mutex);
	if (auto cm = shared.lock())
		return cm;
	// libcamera logs to stderr by itself; stay quiet unless its own
	// LIBCAMERA_LOG_LEVELS asks for it or our category is at debug.
	if (!std::getenv("LIBCAMERA_LOG_LEVELS") &&
	    !thLogCategorylibcamera().enabled(LogLevel::Debug))
		lc::logSetTarget(lc::LoggingTargetNone);
	std::shared_ptr<lc::CameraManager> cm(new lc::CameraManager, [](lc::CameraManager *m) {
		m->stop();
		delete m;
	});
	const int err = cm->start();
	if (err < 0)
		return Error{ ErrorCode::Device,
			      std::string("libcamera: the camera manager did not start: ") +
			              std::strerror(-err) };
	shared = cm;
	return cm;
}

std::string cameraModel(const lc::Camera &camera)
{
	const auto model = camera.properties().get(lc::properties::Model);
	return model ? *model : std::string();
}

std::string describeCameras(const std::vector<std::shared_ptr<lc::Camera>> &cameras)
{
	if (cameras.empty())
		return "libcamera found no camera";
	std::string out = "libcamera found:";
	for (size_t i = 0; i < cameras.size(); i++) {
		const std::string model = cameraModel(*cameras[i]);
		out += " [" + std::to_string(i) + "] " + cameras[i]->id() +
		       (model.empty() ? "" : " (" + model + ")");
	}
	return out;
}

} // namespace

std::string libcameraFormatName(uint32_t code)
{
	for (const FormatName &f : kFormats)
		if (f.fourcc == code)
			return f.name;
	return {};
}

uint32_t libcameraFourcc(const std::string &name)
{
	for (const FormatName &f : kFormats)
		if (name == f.name)
			return f.fourcc;
	return 0;
}

Result<LibcameraConfig> libcameraConfigFromUri(const SourceUri &uri)
{
	Status keys = uri.checkQueryKeys({ "width", "height", "fps", "format" });
	if (!keys)
		return keys.error();
	LibcameraConfig config;
	config.camera = uri.path;
	Result<int64_t> width = uri.queryInt("width", config.width, 16, 16384);
	if (!width)
		return width.error();
	Result<int64_t> height = uri.queryInt("height", config.height, 16, 16384);
	if (!height)
		return height.error();
	Result<double> fps = uri.queryNumber("fps", config.fps, 1, 1000);
	if (!fps)
		return fps.error();
	config.width = static_cast<int>(*width);
	config.height = static_cast<int>(*height);
	config.fps = *fps;
	config.format = uri.queryString("format", "");
	std::transform(config.format.begin(), config.format.end(), config.format.begin(),
	               [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
	if (!config.format.empty() && libcameraFourcc(config.format) == 0)
		return Error{ ErrorCode::InvalidArgument, uri.text + ": format=" + config.format +
			                                          " is not one of " +
			                                          formatList() };
	return config;
}

Result<LibcameraChoice> chooseLibcameraFormat(const std::vector<LibcameraOffer> &offers,
                                              const LibcameraConfig &want, const std::string &uri)
{
	auto offered = [&](const std::string &name) {
		return std::find_if(offers.begin(), offers.end(),
		                    [&](const LibcameraOffer &o) { return o.format == name; });
	};
	std::string list;
	for (const LibcameraOffer &o : offers)
		list += (list.empty() ? "" : ", ") + o.format;
	auto it = offers.end();
	if (!want.format.empty()) {
		it = offered(want.format);
		if (it == offers.end())
			return Error{ ErrorCode::Unsupported,
				      uri + ": the camera has no " + want.format + " (it offers: " +
				              (list.empty() ? "nothing" : list) + ")" };
	} else {
		for (const FormatName &f : kFormats)
			if ((it = offered(f.name)) != offers.end())
				break;
		if (it == offers.end())
			return Error{ ErrorCode::Unsupported,
				      uri + ": the camera offers none of " + formatList() +
				              " (it offers: " + (list.empty() ? "nothing" : list) +
				              ")" };
	}
	LibcameraChoice choice{ it->format, want.width, want.height };
	int64_t best = -1;
	for (const auto &[w, h] : it->sizes) {
		const int64_t d =
		        std::abs(int64_t{ w } - want.width) + std::abs(int64_t{ h } - want.height);
		// On a tie the larger size, which can be scaled down without loss.
		if (best < 0 || d < best || (d == best && w * h > choice.width * choice.height)) {
			best = d;
			choice.width = w;
			choice.height = h;
		}
	}
	return choice;
}

Status convertLibcameraFrame(const std::string &format, int width, int height, const uint8_t *y,
                             size_t yStride, const uint8_t *uv, size_t uvStride, cv::Mat &bgr)
{
	const size_t w = static_cast<size_t>(width);
	if (width <= 0 || height <= 0 || width % 2 != 0 || !y)
		return Error{ ErrorCode::InvalidArgument,
			      format + " frame " + std::to_string(width) + "x" +
			              std::to_string(height) + ": not an even, non-empty size" };
	if (format == "YUYV") {
		if (yStride < 2 * w)
			return Error{ ErrorCode::Corrupt,
				      "YUYV stride " + std::to_string(yStride) +
				              " is less than two bytes a pixel" };
		const cv::Mat src(height, width, CV_8UC2, const_cast<uint8_t *>(y), yStride);
		cv::cvtColor(src, bgr, cv::COLOR_YUV2BGR_YUYV);
		return {};
	}
	if (format == "NV12") {
		if (height % 2 != 0 || !uv || yStride < w || uvStride < w)
			return Error{ ErrorCode::Corrupt,
				      "NV12 frame " + std::to_string(width) + "x" +
				              std::to_string(height) +
				              ": odd height, short stride or no "
				              "chroma plane" };
		const cv::Mat luma(height, width, CV_8UC1, const_cast<uint8_t *>(y), yStride);
		const cv::Mat chroma(height / 2, width / 2, CV_8UC2, const_cast<uint8_t *>(uv),
		                     uvStride);
		cv::cvtColorTwoPlane(luma, chroma, bgr, cv::COLOR_YUV2BGR_NV12);
		return {};
	}
	return Error{ ErrorCode::Unsupported, "no conversion from " + format + " to BGR" };
}

// Longer than any frame interval a camera runs at, short enough that a stalled
// camera is reported while the user is still looking.
constexpr int kReadTimeoutMs = 2000;

struct LibcameraFrameSource::Impl {
	std::string uri;
	FrameFormat format;
	unsigned stride = 0;
	std::shared_ptr<lc::CameraManager> manager;
	std::shared_ptr<lc::Camera> camera;
	bool acquired = false;
	bool started = false;
	std::unique_ptr<lc::CameraConfiguration> config;
	lc::Stream *stream = nullptr;
	std::unique_ptr<lc::FrameBufferAllocator> allocator;
	std::vector<std::unique_ptr<lc::Request>> requests;
	struct Mapping {
		void *address;
		size_t length;
	};
	std::vector<Mapping> mappings;
	std::map<const lc::FrameBuffer *, std::vector<const uint8_t *>> planes;
	std::unique_ptr<MjpegDecoder> mjpeg;
	int64_t firstSequence = -1;

	// Filled on libcamera's thread, emptied by read().
	std::mutex mutex;
	std::condition_variable wake;
	std::vector<lc::Request *> completed; // capacity: every request, so no allocation
	bool interrupted = false;
	bool lost = false;

	void requestCompleted(lc::Request *request)
	{
		{
			std::lock_guard<std::mutex> lock(mutex);
			completed.push_back(request);
		}
		wake.notify_one();
	}

	void disconnected()
	{
		{
			std::lock_guard<std::mutex> lock(mutex);
			lost = true;
		}
		wake.notify_one();
	}

	Status mapBuffers();
	Status start(const LibcameraConfig &want);
	Result<lc::Request *> waitCompleted(int timeoutMs);
	Status requeue(lc::Request *request);
	template <typename F>
	void stamp(lc::Request &request, const lc::FrameMetadata &md, F &frame);

	struct CopyPool;
	std::shared_ptr<CopyPool> pool; // grab()'s copies

	~Impl()
	{
		if (camera) {
			if (started)
				camera->stop();
			camera->requestCompleted.disconnect(this);
			camera->disconnected.disconnect(this);
		}
		requests.clear();
		for (const Mapping &m : mappings)
			munmap(m.address, m.length);
		if (allocator && stream)
			allocator->free(stream);
		allocator.reset();
		if (acquired)
			camera->release();
		camera.reset();
	}
};

// Each dmabuf is mapped once, whole, however many planes share it.
Status LibcameraFrameSource::Impl::mapBuffers()
{
	std::map<int, const uint8_t *> byFd;
	for (const std::unique_ptr<lc::FrameBuffer> &buffer : allocator->buffers(stream)) {
		std::map<int, size_t> lengths;
		for (const lc::FrameBuffer::Plane &plane : buffer->planes())
			lengths[plane.fd.get()] = std::max<size_t>(
			        lengths[plane.fd.get()], size_t{ plane.offset } + plane.length);
		for (const auto &[fd, length] : lengths) {
			if (byFd.count(fd))
				continue;
			void *address = mmap(nullptr, length, PROT_READ, MAP_SHARED, fd, 0);
			if (address == MAP_FAILED)
				return Error{ ErrorCode::Device,
					      uri + ": cannot map a frame buffer: " +
					              std::strerror(errno) };
			mappings.push_back({ address, length });
			byFd[fd] = static_cast<const uint8_t *>(address);
		}
		std::vector<const uint8_t *> &p = planes[buffer.get()];
		for (const lc::FrameBuffer::Plane &plane : buffer->planes())
			p.push_back(byFd[plane.fd.get()] + plane.offset);
	}
	return {};
}

Status LibcameraFrameSource::Impl::start(const LibcameraConfig &want)
{
	config = camera->generateConfiguration({ lc::StreamRole::VideoRecording });
	if (!config || config->size() != 1)
		return Error{ ErrorCode::Unsupported, uri + ": the camera has no video stream" };
	lc::StreamConfiguration &cfg = config->at(0);
	std::vector<LibcameraOffer> offers;
	for (const lc::PixelFormat &pf : cfg.formats().pixelformats()) {
		LibcameraOffer offer;
		offer.format = libcameraFormatName(pf.fourcc());
		if (offer.format.empty())
			offer.format = pf.toString();
		for (const lc::Size &s : cfg.formats().sizes(pf))
			offer.sizes.emplace_back(static_cast<int>(s.width),
			                         static_cast<int>(s.height));
		offers.push_back(std::move(offer));
	}
	Result<LibcameraChoice> choice = chooseLibcameraFormat(offers, want, uri);
	if (!choice)
		return choice.error();
	cfg.pixelFormat = lc::PixelFormat(libcameraFourcc(choice->format));
	cfg.size = lc::Size(static_cast<unsigned>(choice->width),
	                    static_cast<unsigned>(choice->height));
	cfg.bufferCount = std::max(cfg.bufferCount, 4u);
	const lc::CameraConfiguration::Status validated = config->validate();
	if (validated == lc::CameraConfiguration::Invalid)
		return Error{ ErrorCode::Unsupported, uri + ": the camera refused " +
			                                      choice->format + " " +
			                                      std::to_string(choice->width) + "x" +
			                                      std::to_string(choice->height) };
	const std::string name = libcameraFormatName(cfg.pixelFormat.fourcc());
	if (name.empty())
		return Error{ ErrorCode::Unsupported, uri + ": the camera changed the format to " +
			                                      cfg.pixelFormat.toString() +
			                                      ", which we cannot read" };
	if (validated == lc::CameraConfiguration::Adjusted)
		TH_LOG(libcamera, Info)
		        << uri << ": the camera adjusted the stream to " << cfg.toString();
	int err = camera->configure(config.get());
	if (err < 0)
		return Error{ ErrorCode::Device,
			      uri + ": cannot configure the camera: " + std::strerror(-err) };
	stream = cfg.stream();
	stride = cfg.stride;
	format = { static_cast<int>(cfg.size.width), static_cast<int>(cfg.size.height), want.fps,
		   name };
	if (name == "MJPG") {
		auto decoder = MjpegDecoder::create();
		if (!decoder)
			return decoder.error().withContext(uri);
		mjpeg = std::move(*decoder);
	}

	allocator = std::make_unique<lc::FrameBufferAllocator>(camera);
	err = allocator->allocate(stream);
	if (err < 0)
		return Error{ ErrorCode::Device,
			      uri + ": cannot allocate frame buffers: " + std::strerror(-err) };
	Status mapped = mapBuffers();
	if (!mapped)
		return mapped;
	for (const std::unique_ptr<lc::FrameBuffer> &buffer : allocator->buffers(stream)) {
		std::unique_ptr<lc::Request> request = camera->createRequest(requests.size());
		if (!request || request->addBuffer(stream, buffer.get()) < 0)
			return Error{ ErrorCode::Device, uri + ": cannot make a capture request" };
		requests.push_back(std::move(request));
	}
	completed.reserve(requests.size());
	camera->requestCompleted.connect(this, &Impl::requestCompleted);
	camera->disconnected.connect(this, &Impl::disconnected);

	lc::ControlList controls(camera->controls());
	if (camera->controls().find(&lc::controls::FrameDurationLimits) !=
	    camera->controls().end()) {
		const int64_t us = static_cast<int64_t>(1e6 / want.fps);
		const std::array<const int64_t, 2> limits{ us, us };
		controls.set(lc::controls::FrameDurationLimits, lc::Span<const int64_t, 2>(limits));
	}
	err = camera->start(&controls);
	if (err < 0)
		return Error{ ErrorCode::Device,
			      uri + ": cannot start the camera: " + std::strerror(-err) };
	started = true;
	for (const std::unique_ptr<lc::Request> &request : requests)
		if ((err = camera->queueRequest(request.get())) < 0)
			return Error{ ErrorCode::Device,
				      uri + ": cannot queue a request: " + std::strerror(-err) };
	TH_LOG(libcamera, Info) << uri << ": " << cfg.toString() << ", " << requests.size()
	                        << " buffers";
	return {};
}

LibcameraFrameSource::LibcameraFrameSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl))
{}

LibcameraFrameSource::~LibcameraFrameSource() = default;

const FrameFormat &LibcameraFrameSource::format() const
{
	return impl_->format;
}

const std::string &LibcameraFrameSource::uri() const
{
	return impl_->uri;
}

Result<std::unique_ptr<LibcameraFrameSource>>
LibcameraFrameSource::open(const LibcameraConfig &config, const std::string &uri)
{
	auto impl = std::make_unique<Impl>();
	impl->uri = uri.empty() ? "libcamera:" + config.camera : uri;
	if (config.camera.empty())
		return Error{ ErrorCode::InvalidArgument, impl->uri + ": no camera id or index" };
	Result<std::shared_ptr<lc::CameraManager>> cm = cameraManager();
	if (!cm)
		return cm.error().withContext(impl->uri);
	impl->manager = *cm;
	const std::vector<std::shared_ptr<lc::Camera>> cameras = impl->manager->cameras();
	const bool isIndex = std::all_of(config.camera.begin(), config.camera.end(),
	                                 [](unsigned char c) { return std::isdigit(c); });
	if (isIndex) {
		const size_t index = std::strtoul(config.camera.c_str(), nullptr, 10);
		if (index < cameras.size())
			impl->camera = cameras[index];
	} else {
		impl->camera = impl->manager->get(config.camera);
	}
	if (!impl->camera)
		return Error{ ErrorCode::NotFound,
			      impl->uri + ": no such camera (" + describeCameras(cameras) + ")" };
	if (impl->camera->acquire() < 0)
		return Error{ ErrorCode::Device,
			      impl->uri + ": the camera is in use by another process" };
	impl->acquired = true;
	Status st = impl->start(config);
	if (!st)
		return st.error();
	return std::unique_ptr<LibcameraFrameSource>(new LibcameraFrameSource(std::move(impl)));
}

void LibcameraFrameSource::interrupt()
{
	{
		std::lock_guard<std::mutex> lock(impl_->mutex);
		impl_->interrupted = true;
	}
	impl_->wake.notify_one();
}

Result<lc::Request *> LibcameraFrameSource::Impl::waitCompleted(int timeoutMs)
{
	std::unique_lock<std::mutex> lock(mutex);
	// A deadline, so that a camera that stops completing requests without a
	// disconnect (or lost every request) cannot hang the reader.
	const int ms = timeoutMs < 0 ? kReadTimeoutMs : timeoutMs;
	const bool ready = wake.wait_for(lock, std::chrono::milliseconds(ms),
	                                 [&] { return !completed.empty() || interrupted || lost; });
	if (!ready)
		return Error{ ErrorCode::Timeout,
			      uri + ": no frame for " + std::to_string(ms) + " ms" };
	if (interrupted) {
		interrupted = false;
		return Error{ ErrorCode::Timeout, uri + ": read interrupted" };
	}
	if (completed.empty())
		return Error{ ErrorCode::DeviceLost, uri + ": the camera was disconnected" };
	lc::Request *request = completed.front();
	completed.erase(completed.begin());
	return request;
}

// The frame's place in the stream and its time, for read() and grab() alike:
// the sensor's timestamp when the pipeline gives one, else the buffer's.
template <typename F>
void LibcameraFrameSource::Impl::stamp(lc::Request &request, const lc::FrameMetadata &md, F &frame)
{
	if (firstSequence < 0)
		firstSequence = md.sequence;
	frame.index = static_cast<int64_t>(md.sequence) - firstSequence;
	frame.sequence = md.sequence;
	frame.clock = FrameClock::Monotonic;
	const auto sensorNs = request.metadata().get(lc::controls::SensorTimestamp);
	frame.timestampNs = sensorNs ? *sensorNs : static_cast<int64_t>(md.timestamp);
}

Status LibcameraFrameSource::Impl::requeue(lc::Request *request)
{
	// Back to the camera whatever became of its frame. A request that cannot
	// go back drops out of the loop for good: the camera is as good as lost.
	request->reuse(lc::Request::ReuseBuffers);
	const int err = camera->queueRequest(request);
	if (err < 0)
		return Error{ ErrorCode::DeviceLost,
			      uri + ": cannot queue a request again: " + std::strerror(-err) };
	return {};
}

// grab(): the frame is copied once, out of libcamera's buffer into one of a
// small pool of ours, and the request goes back to the camera at once. Handing
// out libcamera's own buffer would tie each request's return to whichever
// thread lets go of the frame last, and starve the camera of requests when a
// consumer holds frames; a copy of a 640x480 frame costs far less than its
// decode. (The V4L2 backend does hand out the driver's buffers: there a
// buffer's return is one ioctl, safe from any thread.)
struct LibcameraFrameSource::Impl::CopyPool {
	struct Buffer : FrameBuffer {
		std::vector<uint8_t> data;
		std::span<const uint8_t> bytes() const override { return data; }
	};
	std::mutex mutex;
	std::vector<std::unique_ptr<Buffer>> free;
};

Result<CapturedFrame> LibcameraFrameSource::grab(int timeoutMs)
{
	Impl &s = *impl_;
	Result<lc::Request *> got = s.waitCompleted(timeoutMs);
	if (!got)
		return got.error();
	lc::Request *request = *got;
	if (!s.pool)
		s.pool = std::make_shared<Impl::CopyPool>();
	std::unique_ptr<Impl::CopyPool::Buffer> copy;
	{
		std::lock_guard<std::mutex> lock(s.pool->mutex);
		if (!s.pool->free.empty()) {
			copy = std::move(s.pool->free.back());
			s.pool->free.pop_back();
		}
	}
	if (!copy)
		copy = std::make_unique<Impl::CopyPool::Buffer>();

	CapturedFrame out;
	Status result;
	if (request->status() == lc::Request::RequestCancelled) {
		result = Error{ ErrorCode::Transient, s.uri + ": a capture request was cancelled" };
	} else {
		lc::FrameBuffer *buffer = request->findBuffer(s.stream);
		const lc::FrameMetadata &md = buffer->metadata();
		s.stamp(*request, md, out);
		out.width = s.format.width;
		out.height = s.format.height;
		out.pixelFormat = s.format.pixelFormat;
		out.bytesPerLine = static_cast<int>(s.stride);
		const std::vector<const uint8_t *> &p = s.planes[buffer];
		const size_t h = static_cast<size_t>(s.format.height);
		if (md.status != lc::FrameMetadata::FrameSuccess) {
			result = Error{ ErrorCode::Transient,
				        s.uri + ": the camera flagged frame " +
				                std::to_string(md.sequence) + " as bad" };
		} else if (s.format.pixelFormat == "MJPG") {
			const size_t used = md.planes()[0].bytesused;
			if (used == 0 || used > buffer->planes()[0].length)
				result =
				        Error{ ErrorCode::Transient,
					       s.uri + ": an MJPEG frame of " +
					               std::to_string(used) +
					               " bytes in a buffer of " +
					               std::to_string(buffer->planes()[0].length) };
			else
				copy->data.assign(p[0], p[0] + used);
		} else if (s.format.pixelFormat == "NV12") {
			// One contiguous Y plane then UV plane, as CapturedFrame has NV12.
			const uint8_t *uv = p.size() > 1 ? p[1] : p[0] + size_t{ s.stride } * h;
			copy->data.resize(size_t{ s.stride } * (h + h / 2));
			std::memcpy(copy->data.data(), p[0], size_t{ s.stride } * h);
			std::memcpy(copy->data.data() + size_t{ s.stride } * h, uv,
			            size_t{ s.stride } * (h / 2));
		} else {
			copy->data.assign(p[0], p[0] + size_t{ s.stride } * h);
		}
	}
	if (Status q = s.requeue(request); !q)
		return q.error();
	if (!result) {
		std::lock_guard<std::mutex> lock(s.pool->mutex);
		s.pool->free.push_back(std::move(copy));
		return result.error();
	}
	// The deleter hands the copy back to the pool, which it keeps alive: a
	// frame may outlive its source.
	std::shared_ptr<Impl::CopyPool> pool = s.pool;
	out.buffer =
	        std::shared_ptr<const FrameBuffer>(copy.release(), [pool](const FrameBuffer *b) {
		        auto *mine =
		                static_cast<Impl::CopyPool::Buffer *>(const_cast<FrameBuffer *>(b));
		        std::lock_guard<std::mutex> lock(pool->mutex);
		        pool->free.emplace_back(mine);
	        });
	return out;
}

Result<bool> LibcameraFrameSource::read(Frame &frame)
{
	Impl &s = *impl_;
	Result<lc::Request *> got = s.waitCompleted(-1);
	if (!got)
		return got.error();
	lc::Request *request = *got;

	Status result;
	if (request->status() == lc::Request::RequestCancelled) {
		result = Error{ ErrorCode::Transient, s.uri + ": a capture request was cancelled" };
	} else {
		lc::FrameBuffer *buffer = request->findBuffer(s.stream);
		const lc::FrameMetadata &md = buffer->metadata();
		s.stamp(*request, md, frame);
		const std::vector<const uint8_t *> &p = s.planes[buffer];
		if (md.status != lc::FrameMetadata::FrameSuccess) {
			result = Error{ ErrorCode::Transient,
				        s.uri + ": the camera flagged frame " +
				                std::to_string(md.sequence) + " as bad" };
		} else if (s.format.pixelFormat == "MJPG") {
			const size_t used = md.planes()[0].bytesused;
			const size_t length = buffer->planes()[0].length;
			if (used == 0 || used > length)
				result = Error{ ErrorCode::Transient,
					        s.uri + ": an MJPEG frame of " +
					                std::to_string(used) +
					                " bytes in a buffer of " +
					                std::to_string(length) };
			else {
				frame.encoded.assign(p[0], p[0] + used);
				result = s.mjpeg->decode(frame.encoded, frame.image);
				if (!result)
					result = Error{ ErrorCode::Transient,
						        s.uri + ": " + result.error().message() };
			}
		} else {
			frame.encoded.clear();
			const uint8_t *uv =
			        p.size() > 1 ? p[1]
			                     : p[0] + size_t{ s.stride } *
			                                       static_cast<size_t>(s.format.height);
			result = convertLibcameraFrame(s.format.pixelFormat, s.format.width,
			                               s.format.height, p[0], s.stride, uv,
			                               s.stride, frame.image);
			if (!result)
				result = Error{ ErrorCode::Transient,
					        s.uri + ": " + result.error().message() };
		}
	}

	if (Status q = s.requeue(request); !q)
		return q.error();
	if (!result)
		return result.error();
	return true;
}

LibcameraCameraList listLibcameraCameras()
{
	LibcameraCameraList out;
	Result<std::shared_ptr<lc::CameraManager>> cm = cameraManager();
	if (!cm) {
		out.reason = cm.error().message();
		return out;
	}
	for (const std::shared_ptr<lc::Camera> &camera : (*cm)->cameras())
		out.cameras.push_back({ camera->id(), cameraModel(*camera) });
	if (out.cameras.empty())
		out.reason =
		        "libcamera found no camera (its pipeline handlers found no device they "
		        "drive)";
	return out;
}

} // namespace th
