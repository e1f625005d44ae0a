#include "tracking/annotated_frames.h"

#include <vector>

#include "capture/source_factory.h"
#include "platform/pts.h"
#include "tracking/face_detector.h"
#include "tracking/frame_selection.h"

namespace th {

int64_t trailingFrameNumber(const std::string &stem)
{
	size_t i = stem.size();
	while (i > 0 && stem[i - 1] >= '0' && stem[i - 1] <= '9')
		--i;
	if (i == stem.size() || stem.size() - i > 12)
		return -1;
	int64_t n = 0;
	for (size_t k = i; k < stem.size(); ++k)
		n = n * 10 + (stem[k] - '0');
	return n;
}

Result<AnnotatedFrames> readAnnotatedFrames(const fs::path &dir, double scale)
{
	// In frame order, so that a fault is reported the same way on every file system.
	std::map<int64_t, fs::path> files;
	std::error_code ec;
	for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
		const fs::path &path = it->path();
		if (path.extension() != ".pts")
			continue;
		const int64_t index = trailingFrameNumber(path.stem().string());
		if (index < 0)
			continue;
		if (auto [at, added] = files.emplace(index, path); !added)
			return Error{ ErrorCode::InvalidArgument,
				      dir.string() + ": " + at->second.filename().string() +
				              " and " + path.filename().string() +
				              " are both frame " + std::to_string(index) };
	}
	if (ec)
		return Error{ ErrorCode::Io, dir.string() + ": cannot list: " + ec.message() };
	if (files.empty())
		return Error{ ErrorCode::NotFound,
			      dir.string() + ": no .pts files with a frame number in their name" };
	AnnotatedFrames truth;
	for (const auto &[index, path] : files) {
		Result<std::vector<double>> xy = readPts(path);
		if (!xy)
			return xy.error();
		if (!truth.empty() &&
		    static_cast<Eigen::Index>(xy->size()) != truth.begin()->second.size())
			return Error{ ErrorCode::Corrupt,
				      path.string() + ": " + std::to_string(xy->size() / 2) +
				              " points, the other files have " +
				              std::to_string(truth.begin()->second.size() / 2) };
		truth[index] = Eigen::Map<Eigen::VectorXd>(xy->data(),
		                                           static_cast<Eigen::Index>(xy->size())) *
		               scale;
	}
	return truth;
}

Result<AnnotatedTrainingSet> chooseAnnotatedTrainingSet(const std::string &videoUri,
                                                        const AnnotatedFrames &truth, int count)
{
	if (truth.empty())
		return Error{ ErrorCode::InvalidArgument, videoUri + ": no annotated frames" };
	Result<std::unique_ptr<FrameSource>> src = openFrameSource(videoUri);
	if (!src)
		return src.error();
	std::vector<int64_t> annotated;
	std::unique_ptr<DlibFaceDetector> finder = DlibFaceDetector::create(0);
	CoveringFrameSelector selector(finder.get());
	std::map<int64_t, cv::Mat> images;
	Frame buffer;
	Status read = forEachFrame(**src, buffer, [&](const Frame &frame) {
		if (frame.index > truth.rbegin()->first)
			return false;
		if (truth.count(frame.index)) {
			annotated.push_back(frame.index);
			selector.add(frame.image);
			images[frame.index] = frame.image.clone();
		}
		return true;
	});
	if (!read)
		return read.error();
	if (annotated.size() < static_cast<size_t>(count))
		return Error{ ErrorCode::InvalidArgument,
			      videoUri + ": " + std::to_string(annotated.size()) +
			              " annotated frames, fewer than the " + std::to_string(count) +
			              " to train on" };
	AnnotatedTrainingSet out;
	for (int i : selector.select(count)) {
		const int64_t f = annotated[static_cast<size_t>(i)];
		out.frames.insert(f);
		out.set.images.push_back(images[f]);
		out.set.shapes.push_back(truth.at(f));
		out.set.names.push_back(std::to_string(f));
	}
	return out;
}

Result<AnnotatedTrainingSet> annotatedTrainingSet(const std::string &videoUri,
                                                  const AnnotatedFrames &truth,
                                                  const std::set<int64_t> &frames)
{
	if (frames.empty())
		return Error{ ErrorCode::InvalidArgument, videoUri + ": no frames to train on" };
	for (int64_t f : frames)
		if (!truth.count(f))
			return Error{ ErrorCode::InvalidArgument,
				      videoUri + ": frame " + std::to_string(f) +
				              " is not annotated and cannot be trained on" };
	Result<std::unique_ptr<FrameSource>> src = openFrameSource(videoUri);
	if (!src)
		return src.error();
	AnnotatedTrainingSet out;
	Frame buffer;
	Status read = forEachFrame(**src, buffer, [&](const Frame &frame) {
		if (frame.index > *frames.rbegin())
			return false;
		if (frames.count(frame.index)) {
			out.frames.insert(frame.index);
			out.set.images.push_back(frame.image.clone());
			out.set.shapes.push_back(truth.at(frame.index));
			out.set.names.push_back(std::to_string(frame.index));
		}
		return true;
	});
	if (!read)
		return read.error();
	for (int64_t f : frames)
		if (!out.frames.count(f))
			return Error{ ErrorCode::InvalidArgument,
				      videoUri + ": has no frame " + std::to_string(f) };
	return out;
}

std::set<int64_t> evenlySpacedFrames(int64_t first, int64_t last, int count)
{
	std::set<int64_t> out;
	if (count <= 1) {
		if (count == 1)
			out.insert(first);
		return out;
	}
	for (int k = 0; k < count; ++k)
		out.insert(first +
		           static_cast<int64_t>(std::llround(static_cast<double>(k) *
		                                             static_cast<double>(last - first) /
		                                             static_cast<double>(count - 1))));
	return out;
}

} // namespace th
