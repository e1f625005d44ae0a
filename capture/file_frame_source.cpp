#include "capture/file_frame_source.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "capture/corpus_layout.h"
#include "capture/image_file.h"
#include "platform/clock.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(FileFrameSource)

namespace {

bool isImageFile(const fs::path &p)
{
	static constexpr std::array<const char *, 14> kExtensions = {
		".png", ".jpg",  ".jpeg", ".bmp", ".ppm", ".pgm", ".pnm",
		".tif", ".tiff", ".webp", ".jp2", ".exr", ".hdr", ".pbm",
	};
	std::string ext = p.extension().string();
	std::transform(ext.begin(), ext.end(), ext.begin(),
	               [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
	return std::find(kExtensions.begin(), kExtensions.end(), ext) != kExtensions.end();
}

int64_t frameTimeNs(int64_t index, double fps)
{
	return static_cast<int64_t>(
	        std::llround(static_cast<double>(index) * static_cast<double>(kNsPerSecond) / fps));
}

} // namespace

Result<std::unique_ptr<FileFrameSource>> FileFrameSource::open(const fs::path &path,
                                                               const std::string &uri)
{
	std::unique_ptr<FileFrameSource> src(new FileFrameSource());
	src->path_ = path;
	src->uri_ = uri.empty() ? "file:" + path.string() : uri;
	std::error_code ec;
	if (!fs::exists(path, ec))
		return Error{ ErrorCode::NotFound, path.string() + ": no such file or folder" };

	if (fs::is_directory(path, ec)) {
		// Explicit increments: the range-for form throws on a listing error.
		for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
			std::error_code typeEc;
			if (it->is_regular_file(typeEc) && isImageFile(it->path()))
				src->images_.push_back(it->path());
		}
		if (ec)
			return Error{ ErrorCode::Io,
				      path.string() + ": cannot list: " + ec.message() };
		if (src->images_.empty()) {
			// A take's folder holds no images (its video is one MJPEG file): say
			// how to open it.
			if (fs::exists(path / corpus_file::kTakeJson, ec)) {
				fs::path take = fs::absolute(path, ec).lexically_normal();
				if (take.filename().empty())
					take = take.parent_path();
				std::string message =
				        path.string() + ": a take's folder, not images";
				if (take.parent_path().filename() == corpus_file::kTakesDir)
					message += ": open it as take:" +
					           take.parent_path().parent_path().string() + "/" +
					           take.filename().string();
				return Error{ ErrorCode::InvalidArgument, message };
			}
			return Error{ ErrorCode::NotFound,
				      path.string() + ": no image files in folder" };
		}
		std::sort(src->images_.begin(), src->images_.end(),
		          [](const fs::path &a, const fs::path &b) {
			          return a.filename().string() < b.filename().string();
		          });
		// The first image fixes the format; all others must match it.
		Frame probe;
		Result<bool> first = src->readImage(probe);
		if (!first)
			return first.error();
		src->next_ = 0;
		src->format_.width = probe.image.cols;
		src->format_.height = probe.image.rows;
		src->format_.fps = kImageFolderFps;
		src->format_.pixelFormat = "BGR3";
		src->frameCount_ = static_cast<int64_t>(src->images_.size());
		return src;
	}

	// A FIFO or a device would block OpenCV's open until a writer appears.
	if (Status s = checkInputFile(path); !s)
		return s.error();
	try {
		if (!src->capture_.open(path.string(), cv::CAP_FFMPEG))
			return Error{ ErrorCode::Corrupt,
				      path.string() + ": not a video OpenCV can decode" };
		src->format_.width = static_cast<int>(src->capture_.get(cv::CAP_PROP_FRAME_WIDTH));
		src->format_.height =
		        static_cast<int>(src->capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
		src->format_.fps = src->capture_.get(cv::CAP_PROP_FPS);
		const double count = src->capture_.get(cv::CAP_PROP_FRAME_COUNT);
		src->frameCount_ = count >= 1 ? static_cast<int64_t>(count) : -1;
	} catch (const cv::Exception &e) {
		return Error{ ErrorCode::Corrupt,
			      path.string() + ": cannot open video: " + e.what() };
	}
	if (src->format_.width <= 0 || src->format_.height <= 0)
		return Error{ ErrorCode::Corrupt, path.string() + ": video has no frame size" };
	if (!std::isfinite(src->format_.fps) || src->format_.fps <= 0 || src->format_.fps > 1000) {
		TH_LOG(FileFrameSource, Warning)
		        << path.string() << ": no usable frame rate in the container; assuming "
		        << kImageFolderFps << " fps";
		src->format_.fps = kImageFolderFps;
	}
	src->format_.pixelFormat = "BGR3";
	return src;
}

Result<bool> FileFrameSource::readImage(Frame &frame)
{
	if (next_ >= static_cast<int64_t>(images_.size()))
		return false;
	const fs::path &file = images_[static_cast<size_t>(next_)];
	// Decoded into frame.image: cv::imread would allocate a new image every time.
	if (Status s = readImageFile(file, frame.image); !s)
		return s.error();
	if (format_.width > 0 &&
	    (frame.image.cols != format_.width || frame.image.rows != format_.height))
		return Error{ ErrorCode::Corrupt,
			      file.string() + ": image is " + std::to_string(frame.image.cols) +
			              "x" + std::to_string(frame.image.rows) +
			              ", the folder's first is " + std::to_string(format_.width) +
			              "x" + std::to_string(format_.height) };
	return true;
}

Result<bool> FileFrameSource::readVideo(Frame &frame)
{
	try {
		// OpenCV cannot tell the end of a file from a frame that does not
		// decode: while the container lists more frames, read on past it (a
		// few seconds' worth at most) rather than end the video there.
		int failures = 0;
		while (!capture_.read(frame.image)) {
			const bool more = frameCount_ > 0 && next_ + failures < frameCount_ - 1;
			if (!more || ++failures > kMaxUndecodableRun) {
				if (frameCount_ > 0 && next_ < frameCount_)
					TH_LOG(FileFrameSource, Warning)
					        << uri_ << ": the video ends after frame "
					        << next_ - 1 << " of the " << frameCount_
					        << " its container lists";
				return false;
			}
		}
		// The frame's own time (its presentation time stamp) gives its index,
		// so a frame that did not decode, or that an edited or variable-rate
		// video does not have, leaves a gap and the frames after it keep their
		// times, against the audio too, instead of moving up.
		const double ms = capture_.get(cv::CAP_PROP_POS_MSEC);
		int64_t index = next_;
		if (std::isfinite(ms) && ms >= 0) {
			if (firstMs_ < 0)
				firstMs_ = ms;
			index = std::max<int64_t>(
			        next_, std::llround((ms - firstMs_) * format_.fps / 1000.0));
		}
		if (index > next_) {
			skipped_ += index - next_;
			TH_LOG(FileFrameSource, Warning)
			        << uri_ << ": no frame " << next_
			        << (index - 1 > next_ ? " to " : "")
			        << (index - 1 > next_ ? std::to_string(index - 1) : std::string())
			        << " (the video's time stamps skip it, or it does not decode); the "
			           "frames after keep their times";
		}
		frame.index = index;
		return true;
	} catch (const cv::Exception &e) {
		return Error{ ErrorCode::Corrupt, uri_ + ": decoding frame " +
			                                  std::to_string(next_) + ": " + e.what() };
	}
}

Result<bool> FileFrameSource::read(Frame &frame)
{
	frame.encoded.clear();
	if (!images_.empty()) {
		Result<bool> got = readImage(frame);
		if (!got || !*got)
			return got;
	} else {
		Result<bool> got = readVideo(frame);
		if (!got || !*got)
			return got;
		frame.timestampNs = frameTimeNs(frame.index, format_.fps);
		next_ = frame.index + 1;
		return true;
	}
	frame.index = next_;
	frame.timestampNs = frameTimeNs(next_, format_.fps);
	next_++;
	return true;
}

} // namespace th
