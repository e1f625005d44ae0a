#include "render/rbf_deformer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Rbf)

namespace {

// The paper's phi(r) = exp(-r / 64), 64 in reference-frame pixels.
constexpr double kPaperSigmaPixels = 64.0;
// Rows of the weight matrix per block of the per-frame product: the block's
// result lives on the stack (64 x 3 floats), so deform() allocates nothing.
constexpr int kBlockRows = 64;

} // namespace

Result<RbfDeformer> RbfDeformer::create(const AvatarMesh &mesh, const AvatarBinding &binding,
                                        const RbfOptions &options)
{
	if (static_cast<size_t>(binding.numPoints()) != mesh.landmarkVertex.size())
		return Error{ ErrorCode::InvalidArgument,
			      "the binding has " + std::to_string(binding.numPoints()) +
			              " points but the mesh " +
			              std::to_string(mesh.landmarkVertex.size()) +
			              " landmark vertices" };
	return create(mesh, binding.meshUnitsPerPixel(), options);
}

Result<RbfDeformer> RbfDeformer::create(const AvatarMesh &mesh, double meshUnitsPerPixel,
                                        const RbfOptions &options)
{
	if (Status s = mesh.validate("the avatar mesh"); !s)
		return s.error();
	const double sigma =
	        options.sigma > 0 ? options.sigma : kPaperSigmaPixels * meshUnitsPerPixel;
	if (!std::isfinite(sigma) || sigma <= 0)
		return Error{ ErrorCode::InvalidArgument,
			      "RBF sigma " + std::to_string(sigma) + " is not a positive length" };
	if (!(options.regularisation >= 0) || !std::isfinite(options.regularisation))
		return Error{ ErrorCode::InvalidArgument,
			      "RBF regularisation must be a non-negative number" };

	RbfDeformer d;
	d.sigma_ = sigma;
	const size_t nv = mesh.numVertices();
	d.rest_.resize(3 * nv);
	std::memcpy(d.rest_.data(), mesh.positions.data(), 3 * nv * sizeof(float));
	d.constrained_.assign(mesh.landmarkVertex.begin(), mesh.landmarkVertex.end());
	std::vector<uint8_t> isConstrained(nv, 0);
	for (uint32_t v : d.constrained_)
		isConstrained[v] = 1;
	for (size_t v = 0; v < nv; ++v)
		if (mesh.face[v] && !isConstrained[v])
			d.interpolated_.push_back(static_cast<uint32_t>(v));

	const Eigen::Index n = static_cast<Eigen::Index>(d.constrained_.size());
	const Eigen::Index m = static_cast<Eigen::Index>(d.interpolated_.size());
	const auto pos = [&](uint32_t v) {
		const glm::vec3 &p = mesh.positions[v];
		return Eigen::Vector3d(p.x, p.y, p.z);
	};
	const auto phi = [sigma](double r) { return std::exp(-r / sigma); };

	// Phi_ik = phi(|p_i - p_k|) over the constrained rest positions (Eq. 5). The
	// exponential kernel is strictly positive definite for distinct points, so
	// Cholesky applies; the ridge keeps it so when points nearly coincide.
	Eigen::MatrixXd Phi(n, n);
	for (Eigen::Index i = 0; i < n; ++i)
		for (Eigen::Index k = 0; k <= i; ++k)
			Phi(i, k) = Phi(k, i) = phi((pos(d.constrained_[static_cast<size_t>(i)]) -
			                             pos(d.constrained_[static_cast<size_t>(k)]))
			                                    .norm());
	Phi.diagonal().array() += options.regularisation;
	Eigen::LLT<Eigen::MatrixXd> llt(Phi);
	if (llt.info() != Eigen::Success)
		return Error{ ErrorCode::InvalidArgument,
			      "the RBF matrix of the constrained vertices is not positive definite "
			      "(coincident constrained vertices?)" };

	// A = K Phi^-1, K_vj = phi(|p_v - p_j|): solve Phi A^T = K^T (Phi symmetric).
	Eigen::MatrixXd Kt(n, m);
	for (Eigen::Index v = 0; v < m; ++v) {
		const Eigen::Vector3d pv = pos(d.interpolated_[static_cast<size_t>(v)]);
		for (Eigen::Index j = 0; j < n; ++j)
			Kt(j, v) = phi((pv - pos(d.constrained_[static_cast<size_t>(j)])).norm());
	}
	const Eigen::MatrixXd At = llt.solve(Kt);
	// Column-major At (n x m) is row-major A (m x n): the rows a_v are contiguous.
	d.weights_.resize(static_cast<size_t>(n * m));
	Eigen::Map<Eigen::MatrixXf>(d.weights_.data(), n, m) = At.cast<float>();

	TH_LOG(Rbf, Debug) << "RBF over " << n << " constrained and " << m
	                   << " interpolated vertices, sigma " << sigma;
	return d;
}

void RbfDeformer::deform(const float *displacements, float *positions) const
{
	using RowMatrixX3f = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
	using BlockResult = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor, kBlockRows, 3>;
	using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

	// Not face: p^(0) exactly (the face's entries are overwritten below).
	std::memcpy(positions, rest_.data(), rest_.size() * sizeof(float));

	// Eq. (4): the constrained vertices take their displacements exactly.
	const Eigen::Index n = static_cast<Eigen::Index>(constrained_.size());
	for (Eigen::Index i = 0; i < n; ++i) {
		const size_t v = constrained_[static_cast<size_t>(i)];
		for (int k = 0; k < 3; ++k)
			positions[3 * v + static_cast<size_t>(k)] += displacements[3 * i + k];
	}

	// Eq. (5): the rest, p^(0) + A u, a block of rows at a time.
	const Eigen::Map<const RowMatrixX3f> u(displacements, n, 3);
	const Eigen::Index m = static_cast<Eigen::Index>(interpolated_.size());
	BlockResult block;
	for (Eigen::Index r0 = 0; r0 < m; r0 += kBlockRows) {
		const Eigen::Index rows = std::min<Eigen::Index>(kBlockRows, m - r0);
		const Eigen::Map<const RowMatrixXf> a(weights_.data() + r0 * n, rows, n);
		block.resize(rows, 3);
		block.noalias() = a * u;
		for (Eigen::Index r = 0; r < rows; ++r) {
			float *p =
			        positions +
			        3 * static_cast<size_t>(interpolated_[static_cast<size_t>(r0 + r)]);
			p[0] += block(r, 0);
			p[1] += block(r, 1);
			p[2] += block(r, 2);
		}
	}
}

} // namespace th
