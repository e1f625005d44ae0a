#include "tracking/face_trajectory.h"

#include "platform/array_file.h"

namespace th {

namespace {
constexpr const char *kMagic = "THPARAMS";
constexpr uint32_t kVersion = 1;
} // namespace

void FaceTrajectory::resize(size_t n, int ts, int ta)
{
	frame.assign(n, 0);
	confidence.assign(n, 0);
	pose.setZero(static_cast<Eigen::Index>(n), 4);
	bs.setZero(static_cast<Eigen::Index>(n), ts);
	ba.setZero(static_cast<Eigen::Index>(n), ta);
}

void FaceTrajectory::set(size_t row, int64_t frameIndex, float conf, const FaceEncoding &e)
{
	const auto r = static_cast<Eigen::Index>(row);
	frame[row] = frameIndex;
	confidence[row] = conf;
	pose.row(r) << e.pose.a, e.pose.b, e.pose.tx, e.pose.ty;
	bs.row(r) = e.bs.transpose();
	ba.row(r) = e.ba.transpose();
}

FaceEncoding FaceTrajectory::encoding(size_t row) const
{
	const auto r = static_cast<Eigen::Index>(row);
	FaceEncoding e;
	e.pose = { pose(r, 0), pose(r, 1), pose(r, 2), pose(r, 3) };
	e.bs = bs.row(r).transpose();
	e.ba = ba.row(r).transpose();
	return e;
}

Status writeFaceTrajectory(const fs::path &path, const FaceTrajectory &t)
{
	ArrayFileWriter w(kMagic, kVersion);
	w.meta()["format"] = "talkinghead-face-trajectory";
	w.meta()["model_fingerprint"] = t.modelFingerprint;
	w.meta()["fps"] = t.fps;
	const auto n = static_cast<int64_t>(t.frames());
	std::vector<int32_t> frames(t.frame.begin(), t.frame.end());
	w.add("frame", std::span<const int32_t>(frames), { n });
	w.add("confidence", std::span<const float>(t.confidence), { n });
	// Row-major on disk: one frame after another.
	const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> pose = t.pose,
	                                                                             bs = t.bs,
	                                                                             ba = t.ba;
	w.add("pose", std::span(pose.data(), static_cast<size_t>(pose.size())), { n, 4 });
	w.add("bs", std::span(bs.data(), static_cast<size_t>(bs.size())), { n, bs.cols() });
	w.add("ba", std::span(ba.data(), static_cast<size_t>(ba.size())), { n, ba.cols() });
	return w.write(path);
}

Result<FaceTrajectory> readFaceTrajectory(const fs::path &path)
{
	Result<ArrayFileReader> r = ArrayFileReader::open(path, kMagic, kVersion);
	if (!r)
		return r.error();
	FaceTrajectory t;
	try {
		if (r->meta().at("format").get<std::string>() != "talkinghead-face-trajectory")
			return r->fault("not a face trajectory");
		t.modelFingerprint = r->meta().at("model_fingerprint").get<uint32_t>();
		t.fps = r->meta().at("fps").get<double>();
	} catch (const nlohmann::json::exception &e) {
		return r->fault(std::string("malformed header: ") + e.what());
	}
	std::vector<int64_t> shape{ -1 };
	Result<std::vector<int32_t>> frames = r->i32("frame", shape);
	if (!frames)
		return frames.error();
	const int64_t n = shape[0];
	shape = { n };
	Result<std::vector<float>> conf = r->f32("confidence", shape);
	if (!conf)
		return conf.error();
	using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
	auto matrix = [&](const char *name, int64_t cols, Eigen::MatrixXd &out) -> Status {
		std::vector<int64_t> s{ n, cols };
		Result<std::vector<double>> v = r->f64(name, s);
		if (!v)
			return v.error();
		out = Eigen::Map<RowMajor>(v->data(), n, s[1]);
		return {};
	};
	Status s = matrix("pose", 4, t.pose);
	if (s)
		s = matrix("bs", -1, t.bs);
	if (s)
		s = matrix("ba", -1, t.ba);
	if (!s)
		return s.error();
	t.frame.assign(frames->begin(), frames->end());
	t.confidence = std::move(*conf);
	return t;
}

Status checkTrajectoryModel(const FaceTrajectory &t, const FaceModel &model, const fs::path &path)
{
	if (t.modelFingerprint != model.fingerprint() || t.bs.cols() != model.shape().numParams() ||
	    t.ba.cols() != model.appearance().numParams())
		return Error{ ErrorCode::InvalidArgument,
			      path.string() + ": made with another face model (fingerprint " +
			              std::to_string(t.modelFingerprint) + ", this model's is " +
			              std::to_string(model.fingerprint()) + ")" };
	return {};
}

} // namespace th
