#include "tracking/landmark_predictor.h"

#include <algorithm>
#include <mutex>

#include <dlib/image_processing.h>
#include <dlib/opencv.h>
#include <dlib/serialize.h>
#include <opencv2/imgproc.hpp>

namespace th {

struct LandmarkPredictor::Impl {
	dlib::shape_predictor predictor;
};

LandmarkPredictor::LandmarkPredictor() = default;
LandmarkPredictor::~LandmarkPredictor() = default;

Result<std::unique_ptr<LandmarkPredictor>> LandmarkPredictor::load(const fs::path &path)
{
	std::error_code ec;
	if (!fs::is_regular_file(path, ec))
		return Error{ ErrorCode::NotFound,
			      path.string() +
			              ": no such file (Debian's libdlib-data installs it)" };
	std::unique_ptr<LandmarkPredictor> p(new LandmarkPredictor);
	p->impl_ = std::make_unique<Impl>();
	try {
		dlib::deserialize(path.string()) >> p->impl_->predictor;
	} catch (const std::exception &e) {
		return Error{ ErrorCode::Corrupt,
			      path.string() + ": not a dlib shape predictor: " + e.what() };
	}
	if (p->impl_->predictor.num_parts() == 0)
		return Error{ ErrorCode::Corrupt, path.string() + ": the predictor has no parts" };
	return p;
}

int LandmarkPredictor::numPoints() const
{
	return static_cast<int>(impl_->predictor.num_parts());
}

Result<std::shared_ptr<const LandmarkPredictor>> LandmarkPredictor::shared()
{
	// Kept for the rest of the process once loaded: a model trained with the
	// mapping and then tracked would otherwise load it twice.
	static std::mutex mutex;
	static std::shared_ptr<const LandmarkPredictor> cached;
	std::lock_guard<std::mutex> lock(mutex);
	if (cached)
		return cached;
	Result<std::unique_ptr<LandmarkPredictor>> p = load();
	if (!p)
		return p.error();
	cached = std::move(*p);
	return cached;
}

ShapeVector LandmarkPredictor::predict(const cv::Mat &image, const FaceBox &box) const
{
	// As in DlibFaceDetector::detect: never keep a header to the caller's frame.
	// The grey copy is made per call (a restart, not every frame) so that
	// trackers on several threads can share one predictor.
	cv::Mat greyCopy;
	const cv::Mat *grey = &image;
	if (image.channels() == 3) {
		cv::cvtColor(image, greyCopy, cv::COLOR_BGR2GRAY);
		grey = &greyCopy;
	}
	dlib::cv_image<unsigned char> view(*grey);
	const dlib::rectangle rect(static_cast<long>(box.x), static_cast<long>(box.y),
	                           static_cast<long>(box.x + box.width),
	                           static_cast<long>(box.y + box.height));
	const dlib::full_object_detection d = impl_->predictor(view, rect);
	ShapeVector s(2 * static_cast<Eigen::Index>(d.num_parts()));
	for (unsigned long i = 0; i < d.num_parts(); ++i) {
		s[2 * static_cast<Eigen::Index>(i)] = static_cast<double>(d.part(i).x());
		s[2 * static_cast<Eigen::Index>(i) + 1] = static_cast<double>(d.part(i).y());
	}
	return s;
}

Result<MarkupMapping> learnPredictorMapping(FaceDetector &detector,
                                            const LandmarkPredictor &predictor,
                                            const std::vector<cv::Mat> &images,
                                            const std::vector<ShapeVector> &shapes)
{
	std::vector<ShapeVector> predicted, truth;
	for (size_t i = 0; i < images.size() && i < shapes.size(); ++i) {
		const std::vector<FaceBox> boxes = detector.detect(images[i]);
		if (const FaceBox *b = boxHoldingShape(boxes, shapes[i])) {
			predicted.push_back(predictor.predict(images[i], *b));
			truth.push_back(shapes[i]);
		}
	}
	if (predicted.size() < 3)
		return Error{ ErrorCode::NotFound,
			      "the face detector found " + std::to_string(predicted.size()) +
			              " of " + std::to_string(images.size()) +
			              " training faces, too few to map the predictor's points" };
	return MarkupMapping::learn(predicted, truth);
}

FaceBox boxAroundShape(const ShapeVector &shape)
{
	double x0 = shape[0], x1 = shape[0], y0 = shape[1], y1 = shape[1];
	for (Eigen::Index i = 0; i < shape.size() / 2; ++i) {
		x0 = std::min(x0, shape[2 * i]);
		x1 = std::max(x1, shape[2 * i]);
		y0 = std::min(y0, shape[2 * i + 1]);
		y1 = std::max(y1, shape[2 * i + 1]);
	}
	return { x0, y0, x1 - x0, y1 - y0, 1.0 };
}

} // namespace th
