#include "tracking/face_detector.h"

#include <algorithm>
#include <cmath>

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_transforms.h>
#include <dlib/opencv.h>
#include <opencv2/imgproc.hpp>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(FaceDetector)

struct DlibFaceDetector::Impl {
	dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
	int upsample = 0;
	cv::Mat grey;
};

std::unique_ptr<DlibFaceDetector> DlibFaceDetector::create(int upsample)
{
	std::unique_ptr<DlibFaceDetector> d(new DlibFaceDetector);
	d->impl_ = std::make_unique<Impl>();
	d->impl_->upsample = std::clamp(upsample, 0, 2);
	return d;
}

std::unique_ptr<DlibFaceDetector> DlibFaceDetector::clone() const
{
	std::unique_ptr<DlibFaceDetector> d(new DlibFaceDetector);
	d->impl_ = std::make_unique<Impl>(Impl{ impl_->detector, impl_->upsample, {} });
	return d;
}

DlibFaceDetector::~DlibFaceDetector() = default;

std::vector<FaceBox> DlibFaceDetector::detect(const cv::Mat &image)
{
	// Our own buffer for the conversion only: a header to a grey `image` kept in it
	// would make the next colour frame's cvtColor write into the caller's buffer.
	const cv::Mat *grey = &image;
	if (image.channels() == 3) {
		cv::cvtColor(image, impl_->grey, cv::COLOR_BGR2GRAY);
		grey = &impl_->grey;
	}
	dlib::cv_image<unsigned char> view(*grey);
	std::vector<dlib::rect_detection> found;
	if (impl_->upsample == 0) {
		impl_->detector(view, found, 0.0);
	} else {
		dlib::array2d<unsigned char> up;
		dlib::assign_image(up, view);
		for (int i = 0; i < impl_->upsample; ++i)
			dlib::pyramid_up(up);
		impl_->detector(up, found, 0.0);
		const double k = std::ldexp(1.0, -impl_->upsample);
		for (dlib::rect_detection &r : found)
			r.rect = dlib::rectangle(static_cast<long>(r.rect.left() * k),
			                         static_cast<long>(r.rect.top() * k),
			                         static_cast<long>(r.rect.right() * k),
			                         static_cast<long>(r.rect.bottom() * k));
	}
	std::vector<FaceBox> boxes;
	for (const dlib::rect_detection &r : found)
		boxes.push_back({ static_cast<double>(r.rect.left()),
		                  static_cast<double>(r.rect.top()),
		                  static_cast<double>(r.rect.width()),
		                  static_cast<double>(r.rect.height()), r.detection_confidence });
	std::sort(boxes.begin(), boxes.end(),
	          [](const FaceBox &a, const FaceBox &b) { return a.score > b.score; });
	return boxes;
}

const FaceBox *boxHoldingShape(const std::vector<FaceBox> &boxes, const ShapeVector &shape)
{
	const Eigen::Vector2d c = shapeCentroid(shape);
	for (const FaceBox &b : boxes)
		if (c.x() >= b.x && c.x() <= b.x + b.width && c.y() >= b.y &&
		    c.y() <= b.y + b.height)
			return &b;
	return nullptr;
}

Result<BoxPrior> learnBoxPrior(FaceDetector &detector, const FaceModel &model,
                               const std::vector<cv::Mat> &images,
                               const std::vector<ShapeVector> &shapes)
{
	BoxPrior p;
	double sumAngle = 0;
	for (size_t i = 0; i < images.size() && i < shapes.size(); ++i) {
		Eigen::VectorXd bs;
		SimilarityTransform pose;
		model.shape().project(shapes[i], bs, pose);
		const Eigen::Vector2d c = shapeCentroid(shapes[i]);
		const std::vector<FaceBox> boxes = detector.detect(images[i]);
		const FaceBox *best = boxHoldingShape(boxes, shapes[i]);
		if (!best)
			continue;
		p.scale += pose.scale() / best->width;
		p.dx += (c.x() - (best->x + best->width / 2)) / best->width;
		p.dy += (c.y() - (best->y + best->height / 2)) / best->width;
		sumAngle += pose.angle();
		++p.samples;
	}
	if (p.samples == 0)
		return Error{ ErrorCode::NotFound,
			      "the face detector found none of the training faces" };
	const double n = p.samples;
	p.scale /= n;
	p.dx /= n;
	p.dy /= n;
	p.rotation = sumAngle / n;
	TH_LOG(FaceDetector, Info) << "box prior from " << p.samples << " of " << images.size()
	                           << " training frames: scale " << p.scale << " x box width";
	return p;
}

ShapeVector shapeFromBox(const FaceModel &model, const BoxPrior &prior, const FaceBox &box)
{
	const double w = box.width;
	const SimilarityTransform pose = SimilarityTransform::fromScaleAngle(
	        prior.scale * w, prior.rotation, box.x + w / 2 + prior.dx * w,
	        box.y + box.height / 2 + prior.dy * w);
	// The model mean is centred on the origin, so the pose's translation is the centroid.
	return pose.apply(model.shape().mean());
}

} // namespace th
