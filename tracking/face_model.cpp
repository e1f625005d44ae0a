#include "tracking/face_model.h"

#include <cmath>
#include <optional>

#include <Eigen/QR>
#include <opencv2/imgproc.hpp>

#include "platform/array_file.h"
#include "platform/log.h"
#include "tracking/eye_closure.h"
#include "tracking/image_pyramid.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(FaceModel)

namespace {

constexpr const char *kMagic = "THFACEMD";
constexpr uint32_t kVersion = 1;

ShapeVector scaled(const ShapeVector &s, double k)
{
	return s * k;
}

std::vector<int64_t> dims(Eigen::Index r, Eigen::Index c)
{
	return { static_cast<int64_t>(r), static_cast<int64_t>(c) };
}

// The residual the fitter would see on an unseen face at its true shape: for each
// training sample, the part of it that a model built without it (appearance modes,
// mean, gain and bias) cannot explain.
double leaveOneOutResidual(const Eigen::MatrixXd &samples, const AppearanceModelOptions &options)
{
	const Eigen::Index n = samples.cols(), d = samples.rows();
	if (n < 3)
		return 0;
	double sum = 0;
	for (Eigen::Index i = 0; i < n; ++i) {
		Eigen::MatrixXd others(d, n - 1);
		for (Eigen::Index j = 0, k = 0; j < n; ++j)
			if (j != i)
				others.col(k++) = samples.col(j);
		Result<AppearanceModel> m = AppearanceModel::trainFromSamples(others, 1, options);
		if (!m)
			return 0;
		Eigen::MatrixXd basis(d, m->numParams() + 2);
		basis.leftCols(m->numParams()) = m->components().cast<double>();
		basis.col(m->numParams()) = m->mean().cast<double>().normalized();
		basis.col(m->numParams() + 1) = Eigen::VectorXd::Ones(d).normalized();
		Eigen::HouseholderQR<Eigen::MatrixXd> qr(basis);
		const Eigen::MatrixXd q =
		        qr.householderQ() * Eigen::MatrixXd::Identity(d, basis.cols());
		const Eigen::VectorXd x = samples.col(i);
		const Eigen::VectorXd r = x - q * (q.transpose() * x);
		sum += r.norm() / std::sqrt(static_cast<double>(d));
	}
	return sum / static_cast<double>(n);
}

} // namespace

Result<FaceModel> FaceModel::train(const std::vector<cv::Mat> &images,
                                   const std::vector<ShapeVector> &shapes,
                                   const FaceModelOptions &options)
{
	if (images.size() != shapes.size())
		return Error{ ErrorCode::InvalidArgument, "need one shape per training image" };
	if (options.fitLevels < 1 || options.fitLevels > 4)
		return Error{ ErrorCode::InvalidArgument, "fit levels must be 1 to 4" };
	if (!(options.appearanceScale > 0.1 && options.appearanceScale <= 8))
		return Error{ ErrorCode::InvalidArgument, "appearance scale must be in (0.1, 8]" };
	if (!(options.fitBorder >= 0 && options.fitBorder <= 1))
		return Error{ ErrorCode::InvalidArgument, "the fit border must be in [0, 1]" };

	FaceModel m;
	// A shape model of the training shapes, with the closing of the eyes.
	auto trainShape = [&](const ShapeModelOptions &o, const char *what) -> Result<ShapeModel> {
		Result<ShapeModel> shape = ShapeModel::train(shapes, o);
		if (!shape || !options.eyeClosureMode)
			return shape;
		if (std::optional<ShapeVector> closure = eyeClosure(shape->mean())) {
			if (Status s = shape->addMode(*closure); s)
				TH_LOG(FaceModel, Info) << what << " mode " << shape->numParams()
				                        << " closes the eyes";
			else
				TH_LOG(FaceModel, Info)
				        << what << ": no eye-closure mode: " << s.error().message();
		} else {
			TH_LOG(FaceModel, Info)
			        << what
			        << ": no eye-closure mode: points 36-47 of the mean "
			           "shape are not iBUG 68 eyes";
		}
		return shape;
	};
	Result<ShapeModel> shape = trainShape(options.shape, "shape");
	if (!shape)
		return shape.error();
	m.shape_ = std::move(*shape);
	if (options.priorShape) {
		Result<ShapeModel> prior = trainShape(*options.priorShape, "prior shape");
		if (!prior)
			return prior.error().withContext("the prior shape model");
		m.priorShape_ = std::move(*prior);
	}
	m.pointScheme_ = options.pointScheme;
	m.appearanceScale_ = options.appearanceScale;
	m.fitFeatures_ = options.fitFeatures;

	double sumScale = 0;
	SimilarityTransform meanPose;
	meanPose.a = meanPose.b = 0;
	for (const ShapeVector &s : shapes) {
		Eigen::VectorXd bs;
		SimilarityTransform pose;
		m.shape_.project(s, bs, pose);
		sumScale += pose.scale();
		meanPose.a += pose.a;
		meanPose.b += pose.b;
		meanPose.tx += pose.tx;
		meanPose.ty += pose.ty;
	}
	const double n = static_cast<double>(shapes.size());
	m.meanScale_ = sumScale / n;
	m.meanPose_ = { meanPose.a / n, meanPose.b / n, meanPose.tx / n, meanPose.ty / n };

	// Triangulate the mean at pixel scale (Subdiv2D works in pixels).
	Result<Triangulation> tri = Triangulation::delaunay(scaled(m.shape_.mean(), m.meanScale_));
	if (!tri)
		return tri.error().withContext("triangulating the mean shape");

	Result<PiecewiseAffineWarp> warp = PiecewiseAffineWarp::create(
	        scaled(m.shape_.mean(), m.meanScale_ * options.appearanceScale), *tri);
	if (!warp)
		return warp.error();
	m.warp_ = std::move(*warp);
	Result<AppearanceModel> app =
	        AppearanceModel::train(m.warp_, images, shapes, 3, options.appearance);
	if (!app)
		return app.error();
	m.appearance_ = std::move(*app);

	// The fitter's grey models, one per pyramid level.
	std::vector<std::vector<cv::Mat>> pyramids(images.size());
	for (size_t i = 0; i < images.size(); ++i) {
		cv::Mat grey;
		toGreyFloat(images[i], grey);
		pyramids[i].push_back(grey);
		cv::Mat rows;
		for (int l = 1; l < options.fitLevels; ++l) {
			cv::Mat down;
			// The tracker's own downsampling, so each level's model sees what
			// the fitter will.
			pyramidDown(pyramids[i].back(), down, rows);
			pyramids[i].push_back(down);
		}
	}
	// The fitter's mesh: the landmarks', or theirs with a ring outside them.
	FitBorder border;
	Triangulation fitTri = *tri;
	if (options.fitBorder > 0) {
		Result<FitBorder> b = FitBorder::around(m.shape_.mean(), options.fitBorder);
		if (!b)
			return b.error().withContext("the fit border");
		border = std::move(*b);
		Result<Triangulation> t = Triangulation::delaunay(
		        border.extended(scaled(m.shape_.mean(), m.meanScale_)));
		if (!t)
			return t.error().withContext("triangulating the fit border");
		fitTri = std::move(*t);
	}
	for (int l = 0; l < options.fitLevels; ++l) {
		FitLevel level;
		level.scale = m.meanScale_ / std::ldexp(1.0, l);
		level.border = border;
		Result<PiecewiseAffineWarp> w = PiecewiseAffineWarp::create(
		        border.extended(scaled(m.shape_.mean(), level.scale)), fitTri);
		if (!w)
			return w.error();
		level.warp = std::move(*w);
		const int channels = options.fitFeatures.channels();
		const Eigen::Index nval =
		        static_cast<Eigen::Index>(level.warp.numPixels()) * channels;
		Eigen::MatrixXd samples(nval, static_cast<Eigen::Index>(images.size()));
		std::vector<float> buf(static_cast<size_t>(nval));
		const double k = 1.0 / std::ldexp(1.0, l);
		FitFeatureExtractor extractor;
		for (size_t i = 0; i < images.size(); ++i) {
			level.warp.warpToReference(
			        extractor.compute(options.fitFeatures,
			                          pyramids[i][static_cast<size_t>(l)]),
			        border.extended(shapes[i] * k), buf.data());
			samples.col(static_cast<Eigen::Index>(i)) =
			        Eigen::Map<Eigen::VectorXf>(buf.data(), nval).cast<double>();
		}
		Result<AppearanceModel> g =
		        AppearanceModel::trainFromSamples(samples, channels, options.fitAppearance);
		if (!g)
			return g.error().withContext("fit level " + std::to_string(l));
		level.grey = std::move(*g);
		level.residualScale = leaveOneOutResidual(samples, options.fitAppearance);
		m.levels_.push_back(std::move(level));
	}
	Status s = m.finish();
	if (!s)
		return s.error();
	TH_LOG(FaceModel, Info) << "face model: " << m.shape_.numPoints() << " points, "
	                        << m.shape_.numParams() << " shape and "
	                        << m.appearance_.numParams() << " appearance modes, "
	                        << m.warp_.numPixels() << " reference pixels, mean face scale "
	                        << m.meanScale_;
	return m;
}

Status FaceModel::finish()
{
	// The fingerprint is the checksum of the model's face space: everything but the
	// box prior (which can be relearned without changing b_s or b_a).
	// (Without the file's own trailing CRC: a CRC over data followed by its CRC is
	// the same constant for every input.)
	const std::string bytes = writer(false).serialise();
	fingerprint_ = crc32(std::string_view(bytes).substr(0, bytes.size() - 4));
	return {};
}

ArrayFileWriter FaceModel::writer(bool full) const
{
	ArrayFileWriter w(kMagic, kVersion);
	nlohmann::json &meta = w.meta();
	meta["format"] = "talkinghead-face-model";
	meta["point_scheme"] = pointScheme_;
	meta["num_points"] = shape_.numPoints();
	meta["mean_scale"] = meanScale_;
	meta["mean_pose"] = { meanPose_.a, meanPose_.b, meanPose_.tx, meanPose_.ty };
	meta["appearance_scale"] = appearanceScale_;
	meta["appearance_channels"] = appearance_.channels();
	nlohmann::json levels = nlohmann::json::array();
	for (const FitLevel &l : levels_)
		levels.push_back({ { "scale", l.scale }, { "residual", l.residualScale } });
	meta["fit_levels"] = levels;
	// Absent without a ring, as for grey levels below.
	const FitBorder none;
	const FitBorder &border = levels_.empty() ? none : levels_.front().border;
	if (!border.empty())
		meta["fit_border"] = { { "width", border.width() },
			               { "outline", border.outline() } };
	// Absent while every limit is the paper's ±3, as for grey levels below.
	if ((shape_.limits().array() != kShapeLimitSds).any())
		meta["shape_limits_sds"] = std::vector<double>(
		        shape_.limits().data(), shape_.limits().data() + shape_.limits().size());
	// Absent for grey levels, so that the models made before features were a
	// choice keep their bytes and fingerprints.
	if (fitFeatures_.kind != FitFeatureKind::Grey)
		meta["fit_features"] = { { "kind", fitFeatures_.name() },
			                 { "epsilon", fitFeatures_.epsilon } };

	// Eigen is column-major: the file holds one mode after another.
	auto addShape = [&](const std::string &prefix, const ShapeModel &shape) {
		const Eigen::Index d = shape.mean().size();
		w.add(prefix + ".mean", std::span(shape.mean().data(), static_cast<size_t>(d)),
		      { d });
		w.add(prefix + ".components",
		      std::span(shape.components().data(),
		                static_cast<size_t>(shape.components().size())),
		      dims(shape.components().cols(), d));
		w.add(prefix + ".variances",
		      std::span(shape.variances().data(),
		                static_cast<size_t>(shape.variances().size())),
		      { shape.variances().size() });
	};
	addShape("shape", shape_);
	// Absent without a prior shape model, so that older models keep their bytes.
	if (priorShape_) {
		const ShapeModel &p = *priorShape_;
		meta["prior_shape_limits_sds"] = std::vector<double>(
		        p.limits().data(), p.limits().data() + p.limits().size());
		addShape("prior_shape", p);
	}
	std::vector<int32_t> tris;
	for (const Triangulation::Triangle &t : warp_.triangulation().triangles())
		tris.insert(tris.end(), t.begin(), t.end());
	w.add("triangles", std::span<const int32_t>(tris),
	      { static_cast<int64_t>(tris.size() / 3), 3 });
	if (!border.empty()) {
		std::vector<int32_t> fitTris;
		for (const Triangulation::Triangle &t :
		     levels_.front().warp.triangulation().triangles())
			fitTris.insert(fitTris.end(), t.begin(), t.end());
		w.add("fit_triangles", std::span<const int32_t>(fitTris),
		      { static_cast<int64_t>(fitTris.size() / 3), 3 });
	}
	auto addApp = [&](const std::string &p, const AppearanceModel &a) {
		w.add(p + ".mean", std::span(a.mean().data(), static_cast<size_t>(a.mean().size())),
		      { a.mean().size() });
		w.add(p + ".components",
		      std::span(a.components().data(), static_cast<size_t>(a.components().size())),
		      dims(a.components().cols(), a.components().rows()));
		w.add(p + ".variances",
		      std::span(a.variances().data(), static_cast<size_t>(a.variances().size())),
		      { a.variances().size() });
	};
	addApp("appearance", appearance_);
	for (size_t l = 0; l < levels_.size(); ++l)
		addApp("level" + std::to_string(l), levels_[l].grey);

	if (full) {
		meta["fingerprint"] = fingerprint_;
		if (boxPrior_)
			meta["box_prior"] = { { "scale", boxPrior_->scale },
				              { "dx", boxPrior_->dx },
				              { "dy", boxPrior_->dy },
				              { "rotation", boxPrior_->rotation },
				              { "samples", boxPrior_->samples } };
		if (predictorMapping_)
			meta["predictor_mapping"] = predictorMapping_->toJson();
	}
	return w;
}

Status FaceModel::save(const fs::path &path) const
{
	return writer(true).write(path);
}

Result<FaceModel> FaceModel::load(const fs::path &path)
{
	Result<ArrayFileReader> r = ArrayFileReader::open(path, kMagic, kVersion);
	if (!r)
		return r.error();
	const nlohmann::json &meta = r->meta();
	auto bad = [&](const std::string &what) { return r->fault(what); };
	try {
		if (meta.at("format").get<std::string>() != "talkinghead-face-model")
			return bad("not a face model");
		FaceModel m;
		m.pointScheme_ = meta.at("point_scheme").get<std::string>();
		const int64_t n = meta.at("num_points").get<int64_t>();
		if (n < 3 || n > 100000)
			return bad("implausible point count " + std::to_string(n));
		m.meanScale_ = meta.at("mean_scale").get<double>();
		const auto pose = meta.at("mean_pose").get<std::vector<double>>();
		if (pose.size() != 4)
			return bad("mean_pose needs 4 numbers");
		m.meanPose_ = { pose[0], pose[1], pose[2], pose[3] };
		m.appearanceScale_ = meta.at("appearance_scale").get<double>();
		if (!(m.meanScale_ > 0 && m.meanScale_ < 1e5 && m.appearanceScale_ > 0 &&
		      m.appearanceScale_ <= 8))
			return bad("implausible scales");

		// The shape model of the arrays `prefix`.*, with the limits of meta
		// `limitsKey` when it is there.
		auto readShape = [&](const std::string &prefix,
		                     const std::string &limitsKey) -> Result<ShapeModel> {
			std::vector<int64_t> sh{ 2 * n };
			Result<std::vector<double>> mean = r->f64(prefix + ".mean", sh);
			if (!mean)
				return mean.error();
			sh = { -1, 2 * n };
			Result<std::vector<double>> comp = r->f64(prefix + ".components", sh);
			if (!comp)
				return comp.error();
			const int64_t ts = sh[0];
			sh = { ts };
			Result<std::vector<double>> var = r->f64(prefix + ".variances", sh);
			if (!var)
				return var.error();
			Result<ShapeModel> shape = ShapeModel::fromParts(
			        Eigen::Map<Eigen::VectorXd>(mean->data(), 2 * n),
			        Eigen::Map<Eigen::MatrixXd>(comp->data(), 2 * n, ts),
			        Eigen::Map<Eigen::VectorXd>(var->data(), ts));
			if (!shape)
				return shape.error().withContext(path.string());
			if (meta.contains(limitsKey)) {
				const auto limits = meta[limitsKey].get<std::vector<double>>();
				if (Status s = shape->setLimits(Eigen::Map<const Eigen::VectorXd>(
				            limits.data(),
				            static_cast<Eigen::Index>(limits.size())));
				    !s)
					return bad(limitsKey + ": " + s.error().message());
			}
			return shape;
		};
		Result<ShapeModel> shape = readShape("shape", "shape_limits_sds");
		if (!shape)
			return shape.error();
		m.shape_ = std::move(*shape);
		if (meta.contains("prior_shape_limits_sds")) {
			Result<ShapeModel> prior =
			        readShape("prior_shape", "prior_shape_limits_sds");
			if (!prior)
				return prior.error();
			// The fitter's mesh is the shape model's mean: a prior shape model
			// about another mean would fit about the wrong shape.
			if ((prior->mean() - m.shape_.mean()).norm() >
			    1e-9 * std::max(1.0, m.shape_.mean().norm()))
				return bad("prior_shape.mean is not shape.mean");
			m.priorShape_ = std::move(*prior);
		} else {
			for (auto [name, dims] : { std::pair{ "prior_shape.mean", 1 },
			                           { "prior_shape.components", 2 },
			                           { "prior_shape.variances", 1 } }) {
				std::vector<int64_t> any(static_cast<size_t>(dims), -1);
				if (r->f64(name, any))
					return bad(std::string(name) +
					           " without prior_shape_limits_sds");
			}
		}

		// A mesh of `points` points from the array `name`.
		auto readMesh = [&](const std::string &name, int points) -> Result<Triangulation> {
			std::vector<int64_t> dims3{ -1, 3 };
			Result<std::vector<int32_t>> tris = r->i32(name, dims3);
			if (!tris)
				return tris.error();
			std::vector<Triangulation::Triangle> tv;
			for (size_t i = 0; i + 2 < tris->size(); i += 3)
				tv.push_back({ (*tris)[i], (*tris)[i + 1], (*tris)[i + 2] });
			Result<Triangulation> t =
			        Triangulation::fromTriangles(std::move(tv), points);
			if (!t)
				return t.error().withContext(path.string());
			return t;
		};
		Result<Triangulation> tri = readMesh("triangles", static_cast<int>(n));
		if (!tri)
			return tri.error();

		auto loadApp = [&](const std::string &p, int channels,
		                   const PiecewiseAffineWarp &warp) -> Result<AppearanceModel> {
			const int64_t dimsExpected =
			        static_cast<int64_t>(warp.numPixels()) * channels;
			std::vector<int64_t> s1{ dimsExpected };
			Result<std::vector<float>> am = r->f32(p + ".mean", s1);
			if (!am)
				return am.error();
			std::vector<int64_t> s2{ -1, dimsExpected };
			Result<std::vector<float>> ac = r->f32(p + ".components", s2);
			if (!ac)
				return ac.error();
			std::vector<int64_t> s3{ s2[0] };
			Result<std::vector<float>> av = r->f32(p + ".variances", s3);
			if (!av)
				return av.error();
			Result<AppearanceModel> a = AppearanceModel::fromParts(
			        Eigen::Map<Eigen::VectorXf>(am->data(), dimsExpected),
			        Eigen::Map<Eigen::MatrixXf>(ac->data(), dimsExpected, s2[0]),
			        Eigen::Map<Eigen::VectorXf>(av->data(), s2[0]), channels);
			if (!a)
				return a.error().withContext(path.string());
			return a;
		};

		Result<PiecewiseAffineWarp> warp = PiecewiseAffineWarp::create(
		        m.shape_.mean() * (m.meanScale_ * m.appearanceScale_), *tri);
		if (!warp)
			return warp.error().withContext(path.string());
		m.warp_ = std::move(*warp);
		Result<AppearanceModel> app =
		        loadApp("appearance", meta.at("appearance_channels").get<int>(), m.warp_);
		if (!app)
			return app.error();
		m.appearance_ = std::move(*app);

		if (meta.contains("fit_features")) {
			const nlohmann::json &f = meta["fit_features"];
			Result<FitFeatureKind> kind =
			        fitFeatureKind(f.at("kind").get<std::string>());
			if (!kind)
				return bad(kind.error().message());
			const double epsilon = f.at("epsilon").get<double>();
			if (!(epsilon > 0 && epsilon <= 1000))
				return bad("fit_features epsilon must be in (0, 1000]");
			m.fitFeatures_ = { *kind, static_cast<float>(epsilon) };
		}
		FitBorder border;
		Triangulation fitTri = *tri;
		if (meta.contains("fit_border")) {
			const nlohmann::json &b = meta["fit_border"];
			Result<FitBorder> fb = FitBorder::fromParts(
			        b.at("outline").get<std::vector<int>>(),
			        b.at("width").get<double>(), static_cast<int>(n));
			if (!fb)
				return bad(fb.error().message());
			border = std::move(*fb);
			Result<Triangulation> t =
			        readMesh("fit_triangles", border.meshPoints(static_cast<int>(n)));
			if (!t)
				return t.error();
			fitTri = std::move(*t);
		} else if (std::vector<int64_t> any{ -1, 3 }; r->i32("fit_triangles", any)) {
			return bad("fit_triangles without fit_border");
		}
		const nlohmann::json &levels = meta.at("fit_levels");
		if (!levels.is_array() || levels.empty() || levels.size() > 4)
			return bad("fit_levels must list 1 to 4 levels");
		for (size_t l = 0; l < levels.size(); ++l) {
			FitLevel level;
			level.scale = levels[l].at("scale").get<double>();
			level.residualScale = levels[l].at("residual").get<double>();
			if (!(level.scale > 0 && level.scale < 1e5))
				return bad("implausible level scale");
			level.border = border;
			Result<PiecewiseAffineWarp> w = PiecewiseAffineWarp::create(
			        border.extended(m.shape_.mean() * level.scale), fitTri);
			if (!w)
				return w.error().withContext(path.string());
			level.warp = std::move(*w);
			Result<AppearanceModel> g = loadApp("level" + std::to_string(l),
			                                    m.fitFeatures_.channels(), level.warp);
			if (!g)
				return g.error();
			level.grey = std::move(*g);
			m.levels_.push_back(std::move(level));
		}
		if (meta.contains("box_prior")) {
			const nlohmann::json &b = meta["box_prior"];
			BoxPrior p;
			p.scale = b.at("scale").get<double>();
			p.dx = b.at("dx").get<double>();
			p.dy = b.at("dy").get<double>();
			p.rotation = b.at("rotation").get<double>();
			p.samples = b.at("samples").get<int>();
			m.boxPrior_ = p;
		}
		if (meta.contains("predictor_mapping")) {
			Result<MarkupMapping> mapping =
			        MarkupMapping::fromJson(meta["predictor_mapping"]);
			if (!mapping)
				return bad(mapping.error().message());
			if (mapping->targetPoints() != m.shape_.numPoints())
				return bad("the predictor mapping places " +
				           std::to_string(mapping->targetPoints()) +
				           " points, the model has " +
				           std::to_string(m.shape_.numPoints()));
			m.predictorMapping_ = std::move(*mapping);
		}
		Status s = m.finish();
		if (!s)
			return s.error();
		if (meta.contains("fingerprint") &&
		    meta["fingerprint"].get<uint32_t>() != m.fingerprint_)
			return bad("contents do not match the recorded fingerprint (saved by an "
			           "older talkinghead, or damaged): retrain it with `talkinghead "
			           "train`");
		return m;
	} catch (const nlohmann::json::exception &e) {
		return bad(std::string("malformed header: ") + e.what());
	}
}

FaceEncoding FaceModel::encode(const cv::Mat &bgr, const ShapeVector &landmarks,
                               std::vector<float> &scratch) const
{
	FaceEncoding e;
	encode(bgr, landmarks, e, scratch);
	return e;
}

void FaceModel::encode(const cv::Mat &bgr, const ShapeVector &landmarks, FaceEncoding &out,
                       std::vector<float> &scratch) const
{
	shape_.project(landmarks, out.bs, out.pose);
	scratch.resize(static_cast<size_t>(appearance_.dims()));
	warp_.warpToReference(bgr, landmarks, scratch.data());
	appearance_.project(scratch.data(), out.ba);
}

ShapeVector FaceModel::landmarks(const FaceEncoding &e) const
{
	return shape_.instance(e.bs, e.pose);
}

void FaceModel::shapeNormalisedImage(const Eigen::VectorXd &ba, cv::Mat &image,
                                     std::vector<float> &scratch) const
{
	scratch.resize(static_cast<size_t>(appearance_.dims()));
	appearance_.instance(ba, scratch.data());
	warp_.toImage(scratch.data(), 3, image);
}

} // namespace th
