#include "synth/synthesised_face.h"

#include <string>

namespace th {

SynthesisedFace::SynthesisedFace(const FaceModel &model, const SimilarityTransform &pose)
        : model_(model), pose_(pose)
{}

Result<SynthesisedFace> SynthesisedFace::create(const FaceModel &model, const Codebook &codebook)
{
	if (model.fingerprint() != codebook.modelFingerprint())
		return Error{ ErrorCode::InvalidArgument,
			      "the codebook was made with another face model (model " +
			              std::to_string(codebook.modelFingerprint()) + ", given " +
			              std::to_string(model.fingerprint()) + ")" };
	if (model.shape().numParams() != codebook.shapeParams() ||
	    model.appearance().numParams() != codebook.appearanceParams())
		return Error{ ErrorCode::InvalidArgument,
			      "the codebook's face space (" +
			              std::to_string(codebook.shapeParams()) + " shape, " +
			              std::to_string(codebook.appearanceParams()) +
			              " appearance parameters) is not the model's" };
	return SynthesisedFace(model, codebook.meanPose());
}

void SynthesisedFace::landmarks(const Synthesis &s, size_t frame, ShapeVector &out)
{
	const ShapeModel &shape = model_.shape();
	// x = pose(x̄ + P_s b_s) (Section 3), as ShapeModel::instance computes it, into
	// reused buffers.
	b_ = s.params.row(static_cast<Eigen::Index>(frame)).head(s.shapeParams).transpose();
	shape_ = shape.mean();
	shape_.noalias() += shape.components() * b_;
	out.resize(shape_.size());
	pose_.apply(shape_.data(), out.data(), shape.numPoints());
}

LandmarkTable SynthesisedFace::landmarks(const Synthesis &s)
{
	LandmarkTable table;
	table.numPoints = model_.shape().numPoints();
	table.frame.resize(s.frames());
	table.xy.resize(s.frames() * 2 * static_cast<size_t>(table.numPoints));
	for (size_t f = 0; f < s.frames(); ++f) {
		table.frame[f] = static_cast<int64_t>(f);
		landmarks(s, f, points_);
		std::copy(points_.data(), points_.data() + points_.size(), table.row(f));
	}
	return table;
}

void SynthesisedFace::shapeNormalisedImage(const Synthesis &s, size_t frame, cv::Mat &out)
{
	b_ = s.params.row(static_cast<Eigen::Index>(frame)).tail(s.appearanceParams).transpose();
	model_.shapeNormalisedImage(b_, out, scratch_);
}

void SynthesisedFace::frame(const Synthesis &s, size_t frame, const cv::Mat &background,
                            cv::Mat &out)
{
	background.copyTo(out);
	shapeNormalisedImage(s, frame, reference_);
	landmarks(s, frame, points_);
	model_.warp().warpFromReference(reference_, points_, out);
}

} // namespace th
