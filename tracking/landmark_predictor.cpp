#include "tracking/landmark_predictor.h"

#include <algorithm>

#include <dlib/image_processing.h>
#include <dlib/opencv.h>
#include <dlib/serialize.h>
#include <opencv2/imgproc.hpp>

namespace th {

struct LandmarkPredictor::Impl {
	dlib::shape_predictor predictor;
	cv::Mat grey;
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

ShapeVector LandmarkPredictor::predict(const cv::Mat &image, const FaceBox &box)
{
	// As in DlibFaceDetector::detect: never keep a header to the caller's frame.
	const cv::Mat *grey = &image;
	if (image.channels() == 3) {
		cv::cvtColor(image, impl_->grey, cv::COLOR_BGR2GRAY);
		grey = &impl_->grey;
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
