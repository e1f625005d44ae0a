#pragma once

// Face detection for (re)initialising the tracker: the first frame, and any frame
// where the fit is judged lost (Section 4's tracker needs a starting point).

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "tracking/face_model.h"

namespace th {

struct FaceBox {
	double x = 0, y = 0, width = 0, height = 0;
	double score = 0;
};

class FaceDetector
{
public:
	virtual ~FaceDetector() = default;
	// Faces in a BGR or grey image, best first.
	virtual std::vector<FaceBox> detect(const cv::Mat &image) = 0;
};

// dlib's frontal face detector (HOG + linear SVM).
class DlibFaceDetector : public FaceDetector
{
public:
	// `upsample`: how many times dlib doubles the image first (finds smaller faces).
	// Building dlib's detector decodes and prepares its filters, which takes
	// seconds: make one and clone() it for each thread.
	static std::unique_ptr<DlibFaceDetector> create(int upsample = 0);
	// A detector of its own (the detector is not safe to share between threads).
	std::unique_ptr<DlibFaceDetector> clone() const;
	~DlibFaceDetector() override;
	std::vector<FaceBox> detect(const cv::Mat &image) override;

private:
	DlibFaceDetector() = default;
	struct Impl;
	std::unique_ptr<Impl> impl_;
};

// The first of `boxes` that holds `shape`'s centroid (the detector's box of a
// labelled face); null when none does.
const FaceBox *boxHoldingShape(const std::vector<FaceBox> &boxes, const ShapeVector &shape);

// Learn where the detector's box puts the model's pose, from training frames
// whose landmarks are known. Fails when the detector finds none of the faces.
Result<BoxPrior> learnBoxPrior(FaceDetector &detector, const FaceModel &model,
                               const std::vector<cv::Mat> &images,
                               const std::vector<ShapeVector> &shapes);

// The model's mean shape placed in a detector box.
ShapeVector shapeFromBox(const FaceModel &model, const BoxPrior &prior, const FaceBox &box);

} // namespace th
