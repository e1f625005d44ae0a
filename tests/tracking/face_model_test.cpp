#include <cmath>
#include <functional>

#include <gtest/gtest.h>

#include "huge_claims.h"
#include "platform/array_file.h"
#include "synthetic_face.h"
#include "temp_dir.h"
#include "tracking/face_model.h"
#include "write_faults.h"

namespace th {
namespace {

void expectMentions(const Error &e, const fs::path &path)
{
	EXPECT_NE(e.message().find(path.string()), std::string::npos) << e.message();
}

// The model at `path` is refused, with the file and `fault` named.
void expectRefused(const fs::path &path, const std::string &fault)
{
	Result<FaceModel> r = FaceModel::load(path);
	ASSERT_FALSE(r) << path;
	expectMentions(r.error(), path);
	EXPECT_NE(r.error().message().find(fault), std::string::npos)
	        << path << ": " << r.error().message();
}

TEST(FaceModel, TrainsOnTheSyntheticFaces)
{
	const FaceModel &m = test::syntheticModel();
	EXPECT_EQ(m.shape().numPoints(), test::kFacePoints);
	// The generator has three articulation parameters.
	EXPECT_EQ(m.shape().numParams(), 3);
	EXPECT_EQ(m.appearance().channels(), 3);
	EXPECT_GE(m.appearance().numParams(), 1);
	EXPECT_EQ(m.pointScheme(), "synthetic22");
	ASSERT_EQ(m.fitLevels().size(), 2u);
	// Level l samples the mean face at 1 / 2^l of its training resolution.
	EXPECT_DOUBLE_EQ(m.fitLevels()[0].scale, m.meanScale());
	EXPECT_DOUBLE_EQ(m.fitLevels()[1].scale, m.meanScale() / 2);
	EXPECT_LT(m.fitLevels()[1].warp.numPixels(), m.fitLevels()[0].warp.numPixels() / 3);
	for (const FitLevel &l : m.fitLevels()) {
		EXPECT_EQ(l.grey.channels(), 1);
		EXPECT_EQ(l.grey.dims(), l.warp.numPixels());
		EXPECT_GT(l.residualScale, 0);
		EXPECT_LT(l.residualScale, 10);
	}
	EXPECT_EQ(m.appearance().dims(), 3 * static_cast<Eigen::Index>(m.warp().numPixels()));
	// The faces are 22 to 26 pixels per face unit; the model's unit is the RMS radius.
	EXPECT_GT(m.meanScale(), 15);
	EXPECT_LT(m.meanScale(), 35);
	EXPECT_NEAR(m.meanPose().scale(), m.meanScale(), 0.05 * m.meanScale());
	EXPECT_NEAR(m.meanPose().tx, 80, 3);
	EXPECT_NEAR(m.meanPose().ty, 80, 3);
	EXPECT_FALSE(m.boxPrior());
	EXPECT_NE(m.fingerprint(), 0u);
}

TEST(FaceModel, EncodesAndReconstructsTrainingFaces)
{
	const FaceModel &m = test::syntheticModel();
	const test::FaceSet set = test::trainingFaces();
	std::vector<float> scratch;
	for (size_t i = 0; i < set.images.size(); ++i) {
		const FaceEncoding e = m.encode(set.images[i], set.shapes[i], scratch);
		ASSERT_EQ(e.bs.size(), m.shape().numParams());
		ASSERT_EQ(e.ba.size(), m.appearance().numParams());
		// The shape space is exact for these faces.
		EXPECT_LT(test::rmsPointError(m.landmarks(e), set.shapes[i]), 0.01) << i;
		EXPECT_NEAR(e.pose.scale() / m.meanScale(), set.params[i].scale / 24, 0.1) << i;
	}
	const FaceEncoding e = m.encode(set.images[0], set.shapes[0], scratch);
	cv::Mat image;
	m.shapeNormalisedImage(e.ba, image, scratch);
	EXPECT_EQ(image.type(), CV_8UC3);
	EXPECT_EQ(image.size(), m.warp().size());
	// The shape-normalised image is the face warped to the mean shape.
	std::vector<float> warped(static_cast<size_t>(m.appearance().dims()));
	m.warp().warpToReference(set.images[0], set.shapes[0], warped.data());
	double sum = 0;
	for (int i = 0; i < m.warp().numPixels(); ++i) {
		const cv::Vec3b px = image.at<cv::Vec3b>(m.warp().pixelY()[static_cast<size_t>(i)],
		                                         m.warp().pixelX()[static_cast<size_t>(i)]);
		for (int c = 0; c < 3; ++c)
			sum += std::abs(
			        static_cast<double>(px[c]) -
			        static_cast<double>(warped[static_cast<size_t>(3 * i + c)]));
	}
	EXPECT_LT(sum / (3.0 * m.warp().numPixels()), 3.0);
}

TEST(FaceModel, RefusesBadTrainingInput)
{
	const test::FaceSet set = test::trainingFaces(4);
	EXPECT_FALSE(FaceModel::train(set.images, { set.shapes[0] }));
	FaceModelOptions o = test::syntheticModelOptions();
	o.fitLevels = 0;
	EXPECT_FALSE(FaceModel::train(set.images, set.shapes, o));
	o = test::syntheticModelOptions();
	o.appearanceScale = 0;
	EXPECT_FALSE(FaceModel::train(set.images, set.shapes, o));
	EXPECT_FALSE(FaceModel::train({ set.images[0], set.images[1] },
	                              { set.shapes[0], set.shapes[1] }));
}

TEST(FaceModel, SaveAndLoadRoundTrip)
{
	const FaceModel &m = test::syntheticModel();
	test::TempDir dir;
	const fs::path path = dir / "face.model";
	ASSERT_TRUE(m.save(path));
	Result<FaceModel> loaded = FaceModel::load(path);
	ASSERT_TRUE(loaded) << loaded.error().message();
	EXPECT_EQ(loaded->fingerprint(), m.fingerprint());
	EXPECT_EQ(loaded->pointScheme(), m.pointScheme());
	EXPECT_EQ(loaded->meanScale(), m.meanScale());
	EXPECT_EQ(loaded->shape().mean(), m.shape().mean());
	EXPECT_EQ(loaded->shape().components(), m.shape().components());
	EXPECT_EQ(loaded->warp().triangulation().triangles(), m.warp().triangulation().triangles());
	EXPECT_EQ(loaded->warp().numPixels(), m.warp().numPixels());
	ASSERT_EQ(loaded->fitLevels().size(), m.fitLevels().size());
	for (size_t l = 0; l < m.fitLevels().size(); ++l) {
		EXPECT_EQ(loaded->fitLevels()[l].scale, m.fitLevels()[l].scale);
		EXPECT_EQ(loaded->fitLevels()[l].residualScale, m.fitLevels()[l].residualScale);
		EXPECT_EQ(loaded->fitLevels()[l].grey.components(),
		          m.fitLevels()[l].grey.components());
		EXPECT_EQ(loaded->fitLevels()[l].warp.numPixels(),
		          m.fitLevels()[l].warp.numPixels());
	}
	// It encodes identically.
	const test::FaceSet set = test::trainingFaces(3);
	std::vector<float> scratch;
	for (size_t i = 0; i < set.images.size(); ++i) {
		const FaceEncoding a = m.encode(set.images[i], set.shapes[i], scratch);
		const FaceEncoding b = loaded->encode(set.images[i], set.shapes[i], scratch);
		EXPECT_EQ(a.bs, b.bs);
		EXPECT_EQ(a.ba, b.ba);
		EXPECT_EQ(a.pose.a, b.pose.a);
		EXPECT_EQ(a.pose.tx, b.pose.tx);
	}
	// Saving the loaded model gives the same bytes.
	ASSERT_TRUE(loaded->save(dir / "again.model"));
	EXPECT_EQ(test::readText(dir / "again.model"), test::readText(path));
}

TEST(FaceModel, KeepsItsFittingFeatures)
{
	const test::FaceSet set = test::trainingFaces();
	FaceModelOptions o = test::syntheticModelOptions();
	o.fitFeatures = { FitFeatureKind::GradientOrientations, 7.5f };
	Result<FaceModel> m = FaceModel::train(set.images, set.shapes, o);
	ASSERT_TRUE(m) << m.error().message();
	for (const FitLevel &l : m->fitLevels()) {
		EXPECT_EQ(l.grey.channels(), 2);
		EXPECT_EQ(l.grey.mean().size(), 2 * l.warp.numPixels());
		EXPECT_GT(l.residualScale, 0);
	}
	// The appearance model of encoding and synthesis stays RGB.
	EXPECT_EQ(m->appearance().channels(), 3);
	EXPECT_NE(m->fingerprint(), test::syntheticModel().fingerprint());
	test::TempDir dir;
	ASSERT_TRUE(m->save(dir / "igo.model"));
	Result<FaceModel> loaded = FaceModel::load(dir / "igo.model");
	ASSERT_TRUE(loaded) << loaded.error().message();
	EXPECT_EQ(loaded->fitFeatures().kind, FitFeatureKind::GradientOrientations);
	EXPECT_EQ(loaded->fitFeatures().epsilon, 7.5f);
	EXPECT_EQ(loaded->fingerprint(), m->fingerprint());
	ASSERT_EQ(loaded->fitLevels().size(), m->fitLevels().size());
	EXPECT_EQ(loaded->fitLevels()[0].grey.components(), m->fitLevels()[0].grey.components());
	ASSERT_TRUE(loaded->save(dir / "again.model"));
	EXPECT_EQ(test::readText(dir / "again.model"), test::readText(dir / "igo.model"));
	// A grey-level model says nothing of features, as before they were a choice.
	ASSERT_TRUE(test::syntheticModel().save(dir / "grey.model"));
	EXPECT_EQ(test::readText(dir / "grey.model").find("fit_features"), std::string::npos);
	EXPECT_NE(test::readText(dir / "igo.model").find("fit_features"), std::string::npos);
}

TEST(FaceModel, KeepsItsFitBorder)
{
	const test::FaceSet set = test::trainingFaces();
	FaceModelOptions o = test::syntheticModelOptions();
	o.fitBorder = 0.12;
	Result<FaceModel> m = FaceModel::train(set.images, set.shapes, o);
	ASSERT_TRUE(m) << m.error().message();
	o.fitBorder = 0;
	Result<FaceModel> none = FaceModel::train(set.images, set.shapes, o);
	ASSERT_TRUE(none) << none.error().message();
	const FaceModel &plain = *none;
	const int n = m->shape().numPoints();
	for (size_t l = 0; l < m->fitLevels().size(); ++l) {
		const FitLevel &level = m->fitLevels()[l];
		ASSERT_FALSE(level.border.empty());
		EXPECT_EQ(level.border.width(), 0.12);
		// The fitter's mesh is the landmarks and the ring, and sees more pixels.
		EXPECT_EQ(level.warp.numPoints(), level.border.meshPoints(n));
		EXPECT_GT(level.warp.numPixels(), plain.fitLevels()[l].warp.numPixels());
		EXPECT_EQ(level.grey.mean().size(), level.warp.numPixels());
		EXPECT_GT(level.residualScale, 0);
	}
	// Encoding and synthesis keep the landmarks' mesh and models.
	EXPECT_EQ(m->warp().numPoints(), n);
	EXPECT_EQ(m->warp().numPixels(), plain.warp().numPixels());
	EXPECT_EQ(m->appearance().mean(), plain.appearance().mean());
	EXPECT_NE(m->fingerprint(), plain.fingerprint());
	// The default has it.
	EXPECT_FALSE(test::syntheticModel().fitLevels()[0].border.empty());

	test::TempDir dir;
	ASSERT_TRUE(m->save(dir / "border.model"));
	Result<FaceModel> loaded = FaceModel::load(dir / "border.model");
	ASSERT_TRUE(loaded) << loaded.error().message();
	EXPECT_EQ(loaded->fingerprint(), m->fingerprint());
	ASSERT_EQ(loaded->fitLevels().size(), m->fitLevels().size());
	EXPECT_EQ(loaded->fitLevels()[1].border.outline(), m->fitLevels()[1].border.outline());
	EXPECT_EQ(loaded->fitLevels()[1].warp.reference(), m->fitLevels()[1].warp.reference());
	EXPECT_EQ(loaded->fitLevels()[0].grey.mean(), m->fitLevels()[0].grey.mean());
	ASSERT_TRUE(loaded->save(dir / "again.model"));
	EXPECT_EQ(test::readText(dir / "again.model"), test::readText(dir / "border.model"));
	// A model without a ring says nothing of one, as before it was a choice.
	ASSERT_TRUE(plain.save(dir / "plain.model"));
	EXPECT_EQ(test::readText(dir / "plain.model").find("fit_border"), std::string::npos);
	EXPECT_TRUE(plain.fitLevels()[0].border.empty());

	o.fitBorder = 1.5;
	EXPECT_FALSE(FaceModel::train(set.images, set.shapes, o));
}

TEST(FaceModel, KeepsThePredictorMappingItIsGiven)
{
	FaceModel m = test::syntheticModel();
	EXPECT_FALSE(m.predictorMapping());
	// The model's own points, perturbed and posed, as a stand-in predictor's.
	std::vector<ShapeVector> predicted, truth;
	for (int k = 0; k < 6; ++k) {
		ShapeVector s = m.shape().instance(
		        Eigen::VectorXd::Zero(m.shape().numParams()),
		        SimilarityTransform::fromScaleAngle(20 + k, 0.05 * k, 80 + k, 80 - k));
		for (Eigen::Index i = 0; i < s.size(); ++i)
			s[i] += 0.3 * std::sin(1.7 * static_cast<double>(i + 13 * k));
		predicted.push_back(s);
		truth.push_back(s);
	}
	Result<MarkupMapping> mapping = MarkupMapping::learn(predicted, truth);
	ASSERT_TRUE(mapping) << mapping.error().message();
	m.setPredictorMapping(*mapping);
	test::TempDir dir;
	ASSERT_TRUE(m.save(dir / "face.model"));
	Result<FaceModel> loaded = FaceModel::load(dir / "face.model");
	ASSERT_TRUE(loaded) << loaded.error().message();
	ASSERT_TRUE(loaded->predictorMapping());
	EXPECT_EQ(loaded->predictorMapping()->toJson(), mapping->toJson());
	EXPECT_EQ(loaded->fingerprint(), m.fingerprint());
}

TEST(FaceModel, DifferentModelsHaveDifferentFingerprints)
{
	// A model trained on fewer faces is another face space: codebooks and
	// trajectories made with one must not pass for the other's.
	const test::FaceSet faces = test::trainingFaces(8);
	Result<FaceModel> other =
	        FaceModel::train(faces.images, faces.shapes, test::syntheticModelOptions());
	ASSERT_TRUE(other) << other.error().message();
	EXPECT_NE(other->fingerprint(), test::syntheticModel().fingerprint());
}

TEST(FaceModel, TheBoxPriorTravelsButIsNotPartOfTheFingerprint)
{
	FaceModel m = test::syntheticModel();
	const uint32_t before = m.fingerprint();
	m.setBoxPrior({ 0.4, 0.01, 0.1, 0.02, 9 });
	EXPECT_EQ(m.fingerprint(), before);
	test::TempDir dir;
	ASSERT_TRUE(m.save(dir / "face.model"));
	Result<FaceModel> loaded = FaceModel::load(dir / "face.model");
	ASSERT_TRUE(loaded) << loaded.error().message();
	ASSERT_TRUE(loaded->boxPrior());
	EXPECT_EQ(loaded->boxPrior()->scale, 0.4);
	EXPECT_EQ(loaded->boxPrior()->dy, 0.1);
	EXPECT_EQ(loaded->boxPrior()->samples, 9);
	EXPECT_EQ(loaded->fingerprint(), before);
}

TEST(FaceModel, RefusesDamagedAndForeignFiles)
{
	const FaceModel &m = test::syntheticModel();
	test::TempDir dir;
	const fs::path good = dir / "face.model";
	ASSERT_TRUE(m.save(good));
	const std::string bytes = test::readText(good);
	ASSERT_GT(bytes.size(), 1000u);

	const fs::path truncated = dir / "truncated.model";
	test::writeText(truncated, bytes.substr(0, bytes.size() / 2));
	const fs::path flipped = dir / "flipped.model";
	std::string f = bytes;
	f[f.size() * 3 / 4] ^= 0x10;
	test::writeText(flipped, f);
	const fs::path zeros = dir / "zeros.model";
	test::writeText(zeros, std::string(bytes.size(), '\0'));
	const fs::path tiny = dir / "tiny.model";
	test::writeText(tiny, "THFACEMD");
	const fs::path foreign = dir / "foreign.model";
	ArrayFileWriter other("THPARAMS", 1);
	other.meta()["format"] = "talkinghead-face-trajectory";
	ASSERT_TRUE(other.write(foreign));
	// The right magic and a valid checksum, but not a face model inside.
	const fs::path hollow = dir / "hollow.model";
	ArrayFileWriter empty("THFACEMD", 1);
	empty.meta()["format"] = "talkinghead-face-model";
	ASSERT_TRUE(empty.write(hollow));
	const fs::path newer = dir / "newer.model";
	ArrayFileWriter future("THFACEMD", 2);
	ASSERT_TRUE(future.write(newer));

	for (const fs::path &p : { truncated, flipped, zeros, tiny, foreign, hollow, newer }) {
		Result<FaceModel> r = FaceModel::load(p);
		ASSERT_FALSE(r) << p;
		EXPECT_EQ(r.error().code(), ErrorCode::Corrupt) << r.error().message();
		expectMentions(r.error(), p);
	}
	EXPECT_NE(FaceModel::load(flipped).error().message().find("checksum"), std::string::npos);
	EXPECT_NE(FaceModel::load(foreign).error().message().find("not a THFACEMD file"),
	          std::string::npos);

	Result<FaceModel> missing = FaceModel::load(dir / "missing.model");
	ASSERT_FALSE(missing);
	EXPECT_EQ(missing.error().code(), ErrorCode::NotFound);
	expectMentions(missing.error(), dir / "missing.model");
}

// The synthetic model saved again as `to` with its meta edited by `edit` and
// without the array `drop` (none when empty), with a valid checksum.
void rewriteModel(
        const fs::path &to, const std::function<void(nlohmann::json &)> &edit,
        const std::string &drop = {},
        const std::function<void(const std::string &, std::vector<double> &)> &editArray = {})
{
	const fs::path from = to.string() + ".orig";
	ASSERT_TRUE(test::syntheticModel().save(from));
	Result<ArrayFileReader> r = ArrayFileReader::open(from, "THFACEMD", 1);
	ASSERT_TRUE(r);
	ArrayFileWriter w("THFACEMD", 1);
	w.meta() = r->meta();
	// Without the recorded fingerprint, which any edit would contradict: the
	// loader's own checks must find each fault (an edit may set one again).
	w.meta().erase("fingerprint");
	edit(w.meta());
	for (const std::string name :
	     { "shape.mean", "shape.components", "shape.variances", "prior_shape.mean",
	       "prior_shape.components", "prior_shape.variances" }) {
		std::vector<int64_t> shape;
		Result<std::vector<double>> v = r->f64(name, shape);
		ASSERT_TRUE(v) << name;
		if (editArray)
			editArray(name, *v);
		if (name != drop)
			w.add(name, std::span<const double>(*v), shape);
	}
	for (const std::string name : { "triangles", "fit_triangles" }) {
		std::vector<int64_t> shape;
		Result<std::vector<int32_t>> tris = r->i32(name, shape);
		ASSERT_TRUE(tris) << name;
		if (name != drop)
			w.add(name, std::span<const int32_t>(*tris), shape);
	}
	for (const std::string p : { "appearance", "level0", "level1" })
		for (const std::string part : { ".mean", ".components", ".variances" }) {
			std::vector<int64_t> s;
			Result<std::vector<float>> v = r->f32(p + part, s);
			ASSERT_TRUE(v) << p + part;
			w.add(p + part, std::span<const float>(*v), s);
		}
	ASSERT_TRUE(w.write(to));
}

TEST(FaceModel, RefusesAFileWhoseContentsContradictItsFingerprint)
{
	// Rewrite a valid model's header with another recorded fingerprint (and a valid
	// checksum): the reader must notice that the contents are not the named model.
	const FaceModel &m = test::syntheticModel();
	test::TempDir dir;
	rewriteModel(dir / "relabelled.model",
	             [&](nlohmann::json &meta) { meta["fingerprint"] = m.fingerprint() ^ 1u; });
	Result<FaceModel> loaded = FaceModel::load(dir / "relabelled.model");
	ASSERT_FALSE(loaded);
	EXPECT_NE(loaded.error().message().find("fingerprint"), std::string::npos)
	        << loaded.error().message();
	expectMentions(loaded.error(), dir / "relabelled.model");
}

TEST(FaceModel, RefusesADamagedFitBorder)
{
	test::TempDir dir;
	const int n = test::syntheticModel().shape().numPoints();
	struct Case {
		const char *name;
		std::function<void(nlohmann::json &)> edit;
		std::string drop;
	};
	const std::vector<Case> cases = {
		{ "outside", [&](nlohmann::json &m) { m["fit_border"]["outline"][0] = n; }, {} },
		{ "repeated",
		  [](nlohmann::json &m) {
		          m["fit_border"]["outline"][1] = m["fit_border"]["outline"][0];
		  },
		  {} },
		{ "wide", [](nlohmann::json &m) { m["fit_border"]["width"] = 2.0; }, {} },
		{ "short",
		  [](nlohmann::json &m) {
		          m["fit_border"]["outline"] = { 0, 1 };
		  },
		  {} },
		{ "no-mesh", [](nlohmann::json &) {}, "fit_triangles" },
		{ "no-ring", [](nlohmann::json &m) { m.erase("fit_border"); }, {} },
	};
	for (const Case &c : cases) {
		const fs::path p = dir / (std::string(c.name) + ".model");
		rewriteModel(p, c.edit, c.drop);
		Result<FaceModel> r = FaceModel::load(p);
		ASSERT_FALSE(r) << c.name;
		expectMentions(r.error(), p);
	}
	// Untouched, the same rewrite loads.
	rewriteModel(dir / "same.model", [](nlohmann::json &) {});
	EXPECT_TRUE(FaceModel::load(dir / "same.model"));
}

TEST(FaceModel, KeepsItsShapeLimits)
{
	// The default lets the fitters take each shape parameter to ±5 deviations;
	// the file keeps that, and a model at the paper's ±3 is written as before
	// the limit was a choice.
	const FaceModel &m = test::syntheticModel();
	ASSERT_GT(m.shape().numParams(), 0);
	EXPECT_TRUE((m.shape().limits().array() == 5.0).all());
	test::TempDir dir;
	ASSERT_TRUE(m.save(dir / "five.model"));
	Result<FaceModel> loaded = FaceModel::load(dir / "five.model");
	ASSERT_TRUE(loaded) << loaded.error().message();
	EXPECT_EQ(loaded->shape().limits(), m.shape().limits());

	const test::FaceSet set = test::trainingFaces();
	FaceModelOptions o = test::syntheticModelOptions();
	o.shape.limitSds = kShapeLimitSds;
	Result<FaceModel> three = FaceModel::train(set.images, set.shapes, o);
	ASSERT_TRUE(three) << three.error().message();
	ASSERT_TRUE(three->save(dir / "three.model"));
	Result<ArrayFileReader> r = ArrayFileReader::open(dir / "three.model", "THFACEMD", 1);
	ASSERT_TRUE(r);
	EXPECT_FALSE(r->meta().contains("shape_limits_sds"));
	Result<FaceModel> again = FaceModel::load(dir / "three.model");
	ASSERT_TRUE(again) << again.error().message();
	EXPECT_TRUE((again->shape().limits().array() == kShapeLimitSds).all());
	// Encoding and synthesis are the same; the fingerprint, like the ring's,
	// tells the two models apart.
	EXPECT_EQ(three->appearance().mean(), m.appearance().mean());
	EXPECT_EQ(three->shape().components(), m.shape().components());
	EXPECT_NE(three->fingerprint(), m.fingerprint());
}

TEST(FaceModel, RefusesDamagedShapeLimits)
{
	test::TempDir dir;
	const int t = test::syntheticModel().shape().numParams();
	std::vector<double> oneBad(static_cast<size_t>(t), 5.0);
	oneBad.back() = 0;
	struct Case {
		const char *name;
		nlohmann::json value;
		const char *says;
	};
	const std::vector<Case> cases = {
		{ "short", std::vector<double>(static_cast<size_t>(t - 1), 5.0),
		  "shape limits for" },
		{ "empty", nlohmann::json::array(), "shape limits for" },
		{ "zero", std::vector<double>(static_cast<size_t>(t), 0.0), "must be in" },
		{ "one-bad", oneBad, "must be in" },
		{ "huge", std::vector<double>(static_cast<size_t>(t), 1e9), "must be in" },
		{ "text", "five", "malformed" },
	};
	for (const Case &c : cases) {
		const fs::path p = dir / (std::string(c.name) + ".model");
		rewriteModel(p, [&](nlohmann::json &m) { m["shape_limits_sds"] = c.value; });
		expectRefused(p, c.says);
	}
	// Limits that differ by mode (trained modes and an added one) are read as
	// they are, and written again.
	std::vector<double> mixed(static_cast<size_t>(t), 5.0);
	mixed.back() = 2.5;
	rewriteModel(dir / "mixed.model",
	             [&](nlohmann::json &m) { m["shape_limits_sds"] = mixed; });
	Result<FaceModel> r = FaceModel::load(dir / "mixed.model");
	ASSERT_TRUE(r) << r.error().message();
	const Eigen::VectorXd &limits = r->shape().limits();
	EXPECT_EQ(std::vector<double>(limits.data(), limits.data() + limits.size()), mixed);
	ASSERT_TRUE(r->save(dir / "again.model"));
	Result<FaceModel> again = FaceModel::load(dir / "again.model");
	ASSERT_TRUE(again) << again.error().message();
	EXPECT_EQ(again->shape().limits(), limits);
}

TEST(FaceModel, KeepsThePriorShapeModel)
{
	// The maximum a posteriori fitter's shape model keeps more of the variance
	// than the shape model, without a box on the learned modes; the file keeps
	// it, and a model trained without one is written as before it existed.
	const FaceModel &m = test::syntheticModel();
	ASSERT_TRUE(m.hasPriorShape());
	const ShapeModel &prior = m.priorShape();
	EXPECT_EQ(prior.mean(), m.shape().mean());
	EXPECT_TRUE((prior.limits().array() == kMaxShapeLimitSds).all());
	test::TempDir dir;
	ASSERT_TRUE(m.save(dir / "prior.model"));
	Result<FaceModel> loaded = FaceModel::load(dir / "prior.model");
	ASSERT_TRUE(loaded) << loaded.error().message();
	ASSERT_TRUE(loaded->hasPriorShape());
	EXPECT_EQ(loaded->priorShape().components(), prior.components());
	EXPECT_EQ(loaded->priorShape().variances(), prior.variances());
	EXPECT_EQ(loaded->priorShape().limits(), prior.limits());
	EXPECT_EQ(loaded->fingerprint(), m.fingerprint());

	// The synthetic faces move in three ways, so the default model has three
	// modes in both; a shape model cut to one keeps the prior's first mode.
	const test::FaceSet set = test::trainingFaces();
	FaceModelOptions o = test::syntheticModelOptions();
	o.shape.maxComponents = 1;
	Result<FaceModel> narrow = FaceModel::train(set.images, set.shapes, o);
	ASSERT_TRUE(narrow) << narrow.error().message();
	ASSERT_EQ(narrow->shape().numParams(), 1);
	EXPECT_EQ(narrow->priorShape().numParams(), prior.numParams());
	EXPECT_GT(narrow->priorShape().numParams(), 1);
	EXPECT_NEAR(std::abs(narrow->priorShape().components().col(0).dot(
	                    narrow->shape().components().col(0))),
	            1.0, 1e-9);
	EXPECT_NEAR(narrow->priorShape().variances()[0], narrow->shape().variances()[0], 1e-12);

	o = test::syntheticModelOptions();
	o.priorShape.reset();
	Result<FaceModel> none = FaceModel::train(set.images, set.shapes, o);
	ASSERT_TRUE(none) << none.error().message();
	EXPECT_FALSE(none->hasPriorShape());
	EXPECT_EQ(&none->priorShape(), &none->shape());
	ASSERT_TRUE(none->save(dir / "none.model"));
	Result<ArrayFileReader> r = ArrayFileReader::open(dir / "none.model", "THFACEMD", 1);
	ASSERT_TRUE(r);
	EXPECT_FALSE(r->meta().contains("prior_shape_limits_sds"));
	std::vector<int64_t> any{ -1 };
	EXPECT_FALSE(r->f64("prior_shape.mean", any));
	Result<FaceModel> again = FaceModel::load(dir / "none.model");
	ASSERT_TRUE(again) << again.error().message();
	EXPECT_FALSE(again->hasPriorShape());
	// Encoding and synthesis are the same; the fingerprint tells them apart.
	EXPECT_EQ(none->shape().components(), m.shape().components());
	EXPECT_EQ(none->appearance().mean(), m.appearance().mean());
	EXPECT_NE(none->fingerprint(), m.fingerprint());
}

TEST(FaceModel, RefusesADamagedPriorShapeModel)
{
	test::TempDir dir;
	const int t = test::syntheticModel().priorShape().numParams();
	struct Case {
		const char *name;
		std::function<void(nlohmann::json &)> edit;
		std::string drop;
		const char *says;
	};
	const std::vector<Case> cases = {
		{ "no-limits", [](nlohmann::json &m) { m.erase("prior_shape_limits_sds"); }, "",
		  "prior_shape.mean without prior_shape_limits_sds" },
		{ "short-limits",
		  [&](nlohmann::json &m) {
		          m["prior_shape_limits_sds"] =
		                  std::vector<double>(static_cast<size_t>(t - 1), 5.0);
		  },
		  "", "shape limits for" },
		{ "zero-limits",
		  [&](nlohmann::json &m) {
		          m["prior_shape_limits_sds"] =
		                  std::vector<double>(static_cast<size_t>(t), 0.0);
		  },
		  "", "must be in" },
		{ "no-variances", [](nlohmann::json &) {}, "prior_shape.variances",
		  "prior_shape.variances" },
		{ "no-components", [](nlohmann::json &) {}, "prior_shape.components",
		  "prior_shape.components" },
		{ "no-mean", [](nlohmann::json &) {}, "prior_shape.mean", "prior_shape.mean" },
		{ "stray-components", [](nlohmann::json &m) { m.erase("prior_shape_limits_sds"); },
		  "prior_shape.mean", "prior_shape.components without prior_shape_limits_sds" },
	};
	for (const Case &c : cases) {
		const fs::path p = dir / (std::string(c.name) + ".model");
		rewriteModel(p, c.edit, c.drop);
		expectRefused(p, c.says);
	}
	// A prior shape model about another mean than the shape model's.
	const fs::path moved = dir / "moved-mean.model";
	rewriteModel(
	        moved, [](nlohmann::json &) {}, {},
	        [](const std::string &name, std::vector<double> &v) {
		        if (name == "prior_shape.mean")
			        v[0] += 0.01;
	        });
	expectRefused(moved, "prior_shape.mean is not shape.mean");
}

TEST(FaceModel, SaveSurvivesWriteFaults)
{
	const FaceModel &m = test::syntheticModel();
	test::TempDir dir;
	test::checkWriteFaults(dir / "face.model", [&](const fs::path &p) { return m.save(p); });
}

TEST(FaceModel, AFileClaimingGigabytesIsRefusedBeforeAllocating)
{
	const FaceModel &m = test::syntheticModel();
	test::TempDir dir;
	const fs::path file = dir / "face.model";
	ASSERT_TRUE(m.save(file));
	test::expectArrayClaimRefused(file, [](const fs::path &p) {
		auto loaded = FaceModel::load(p);
		return loaded ? Status() : Status(loaded.error());
	});
}

} // namespace
} // namespace th
