#include "tracking/shape_model.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/QR>

#include "platform/log.h"
#include "tracking/pca.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(ShapeModel)

namespace {

// Centre on the origin and scale to unit RMS radius.
ShapeVector normalise(const ShapeVector &s)
{
	const Eigen::Vector2d c = shapeCentroid(s);
	const double r = shapeRmsRadius(s);
	ShapeVector out(s.size());
	for (Eigen::Index i = 0; i < s.size() / 2; ++i) {
		out[2 * i] = (s[2 * i] - c.x()) / r;
		out[2 * i + 1] = (s[2 * i + 1] - c.y()) / r;
	}
	return out;
}

// A limit a model may hold, and the words for it: train(), setLimits() and
// addMode() take the same range.
bool isLimit(double sds)
{
	return sds > 0 && sds <= kMaxShapeLimitSds;
}

std::string limitRange()
{
	return "(0, " + std::to_string(static_cast<int>(kMaxShapeLimitSds)) +
	       "] standard deviations";
}

} // namespace

Result<ShapeModel> ShapeModel::train(const std::vector<ShapeVector> &shapes,
                                     const ShapeModelOptions &options)
{
	if (!isLimit(options.limitSds))
		return Error{ ErrorCode::InvalidArgument,
			      "the shape parameters' limit must be in " + limitRange() };
	if (shapes.size() < 3)
		return Error{ ErrorCode::InvalidArgument,
			      "a shape model needs at least 3 training shapes, got " +
			              std::to_string(shapes.size()) };
	const Eigen::Index dims = shapes.front().size();
	if (dims < 6 || dims % 2 != 0)
		return Error{ ErrorCode::InvalidArgument, "a shape needs at least 3 points" };
	for (size_t i = 0; i < shapes.size(); ++i) {
		if (shapes[i].size() != dims)
			return Error{ ErrorCode::InvalidArgument,
				      "training shape " + std::to_string(i) + " has " +
				              std::to_string(shapes[i].size() / 2) +
				              " points, shape 0 has " + std::to_string(dims / 2) };
		if (!shapes[i].allFinite() || shapeRmsRadius(shapes[i]) <= 0)
			return Error{ ErrorCode::InvalidArgument,
				      "training shape " + std::to_string(i) + " is degenerate" };
	}

	// Generalised Procrustes analysis: align every shape to the current mean,
	// re-estimate the mean, keep it centred, unit-sized and in the orientation of
	// the first shape, until the mean stops moving.
	ShapeVector mean = normalise(shapes.front());
	std::vector<ShapeVector> aligned(shapes.size());
	for (int iter = 0; iter < 100; ++iter) {
		ShapeVector sum = ShapeVector::Zero(dims);
		for (size_t i = 0; i < shapes.size(); ++i) {
			aligned[i] = alignSimilarity(shapes[i], mean).apply(shapes[i]);
			sum += aligned[i];
		}
		ShapeVector next = normalise(sum / static_cast<double>(shapes.size()));
		next = alignSimilarity(next, mean).apply(next);
		next = normalise(next);
		const double change = (next - mean).norm();
		mean = next;
		if (change < 1e-10)
			break;
	}
	// Final alignment to the converged mean.
	Eigen::MatrixXd samples(dims, static_cast<Eigen::Index>(shapes.size()));
	for (size_t i = 0; i < shapes.size(); ++i)
		samples.col(static_cast<Eigen::Index>(i)) =
		        alignSimilarity(shapes[i], mean).apply(shapes[i]);

	PcaOptions po;
	po.varianceShare = options.varianceShare;
	po.maxComponents = options.maxComponents;
	Result<PcaBasis> pca = computePca(samples, po);
	if (!pca)
		return pca.error().withContext("shape model");

	ShapeModel m;
	m.mean_ = mean;
	m.components_ = pca->components;
	m.variances_ = pca->variances;
	m.limits_ = Eigen::VectorXd::Constant(m.variances_.size(), options.limitSds);
	TH_LOG(ShapeModel, Info) << "trained on " << shapes.size() << " shapes of " << dims / 2
	                         << " points: " << m.numParams() << " modes for "
	                         << 100 * pca->variances.sum() / pca->totalVariance
	                         << "% of the variance";
	return m;
}

Result<ShapeModel> ShapeModel::fromParts(ShapeVector mean, Eigen::MatrixXd components,
                                         Eigen::VectorXd variances)
{
	if (mean.size() < 6 || mean.size() % 2 != 0 || components.rows() != mean.size() ||
	    components.cols() != variances.size() || components.cols() < 1)
		return Error{ ErrorCode::Corrupt, "shape model parts have inconsistent sizes" };
	if (!mean.allFinite() || !components.allFinite() || !variances.allFinite())
		return Error{ ErrorCode::Corrupt, "shape model holds non-finite numbers" };
	ShapeModel m;
	m.mean_ = std::move(mean);
	m.components_ = std::move(components);
	m.variances_ = std::move(variances);
	m.limits_ = Eigen::VectorXd::Constant(m.variances_.size(), kShapeLimitSds);
	return m;
}

Status ShapeModel::setLimits(const Eigen::VectorXd &limits)
{
	if (limits.size() != variances_.size())
		return Error{ ErrorCode::Corrupt,
			      std::to_string(limits.size()) + " shape limits for " +
			              std::to_string(variances_.size()) + " modes" };
	for (Eigen::Index k = 0; k < limits.size(); ++k)
		if (!isLimit(limits[k]))
			return Error{ ErrorCode::Corrupt, "shape limit " + std::to_string(k) +
				                                  " must be in " + limitRange() };
	limits_ = limits;
	return {};
}

Status ShapeModel::addMode(const ShapeVector &direction, double sds)
{
	if (direction.size() != mean_.size() || !direction.allFinite() || !isLimit(sds))
		return Error{ ErrorCode::InvalidArgument,
			      "a shape mode needs a finite direction of the model's size and a "
			      "range in " +
			              limitRange() };
	// The pose directions at the mean, then the modes there are.
	Eigen::MatrixXd span(mean_.size(), 4 + components_.cols());
	span.leftCols(4) = similarityDirections(mean_);
	span.rightCols(components_.cols()) = components_;
	// Twice Gram-Schmidt against an orthonormal basis of that span, for a
	// remainder orthogonal to working precision.
	const Eigen::HouseholderQR<Eigen::MatrixXd> qr(span);
	const Eigen::MatrixXd q =
	        qr.householderQ() * Eigen::MatrixXd::Identity(span.rows(), span.cols());
	ShapeVector rest = direction;
	for (int pass = 0; pass < 2; ++pass)
		rest -= q * (q.transpose() * rest);
	const double norm = rest.norm();
	if (norm < 1e-6 * std::max(1e-300, direction.norm()))
		return Error{ ErrorCode::InvalidArgument,
			      "the new shape mode lies within the pose and the modes there are" };
	components_.conservativeResize(Eigen::NoChange, components_.cols() + 1);
	components_.col(components_.cols() - 1) = rest / norm;
	variances_.conservativeResize(variances_.size() + 1);
	variances_[variances_.size() - 1] = (norm / sds) * (norm / sds);
	limits_.conservativeResize(limits_.size() + 1);
	limits_[limits_.size() - 1] = sds;
	return {};
}

ShapeVector ShapeModel::instance(const Eigen::VectorXd &bs) const
{
	return mean_ + components_ * bs;
}

ShapeVector ShapeModel::instance(const Eigen::VectorXd &bs, const SimilarityTransform &pose) const
{
	return pose.apply(instance(bs));
}

void ShapeModel::project(const ShapeVector &shape, Eigen::VectorXd &bs,
                         SimilarityTransform &pose) const
{
	// Alternate pose and shape: align the current model instance to the target,
	// then read b_s from the target brought back to the model frame. Two rounds
	// reach the fixed point to well below a hundredth of a pixel in practice.
	//
	// The live tracker projects every frame: the model instance and the
	// target in the model frame are kept per thread, so that projecting
	// allocates nothing once a thread has projected a shape of this size.
	bs.setZero(numParams());
	pose = SimilarityTransform{};
	if (shape.size() != mean_.size())
		return; // not this model's shape (callers check; nothing is read past it)
	thread_local ShapeVector model, local;
	model.resize(mean_.size());
	local.resize(mean_.size());
	for (int round = 0; round < 3; ++round) {
		model.noalias() = components_ * bs;
		model += mean_;
		pose = alignSimilarity(model, shape);
		pose.inverse().apply(shape.data(), local.data(),
		                     static_cast<int>(shape.size() / 2));
		local -= mean_;
		bs.noalias() = components_.transpose() * local;
	}
}

void ShapeModel::clampParams(Eigen::VectorXd &bs) const
{
	for (Eigen::Index k = 0; k < bs.size() && k < variances_.size(); ++k) {
		const double limit = limits_[k] * std::sqrt(variances_[k]);
		bs[k] = std::clamp(bs[k], -limit, limit);
	}
}

void ShapeModel::clampParams(Eigen::VectorXd &bs, double sds) const
{
	for (Eigen::Index k = 0; k < bs.size() && k < variances_.size(); ++k) {
		const double limit = sds * std::sqrt(variances_[k]);
		bs[k] = std::clamp(bs[k], -limit, limit);
	}
}

double ShapeModel::mahalanobis2(const Eigen::VectorXd &bs) const
{
	return (bs.array().square() / variances_.array().max(1e-12)).sum();
}

} // namespace th
