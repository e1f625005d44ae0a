// warp_bench: the pieces of the tracker's hot path, on a face model trained from
// the synthetic talker (fixtures/face) at the paper's capture size (360x288):
// the piecewise affine warp to the reference frame, one project-out inverse
// compositional iteration and a whole fit, the fitter's per-frame image
// preparation, and FaceModel::encode (Section 4). Google Benchmark; single thread.

#include <array>
#include <cstdio>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "fixtures/face/talking_face.h"
#include "platform/htk_label.h"
#include "tracking/aam_fitter.h"
#include "tracking/alternating_ic.h"
#include "tracking/appearance_model.h"
#include "tracking/face_model.h"
#include "tracking/face_tracker.h"
#include "tracking/map_project_out_ic.h"
#include "tracking/project_out_ic.h"
#include "tracking/robust_project_out_ic.h"

namespace th {
namespace {

constexpr double kFps = 25.0;
constexpr int kTrainFrames = 30;

// A model, and frames it was not trained on with their true landmarks.
struct Setup {
	FaceModel model;
	std::vector<cv::Mat> frames; // BGR, 360x288
	std::vector<ShapeVector> shapes;
	std::string error; // non-empty: the model could not be trained
};

std::vector<Label> phones()
{
	std::vector<Label> labels;
	int64_t at = 0;
	for (const char *name : { "sil", "m", "aa", "p", "iy", "f",  "uw", "th", "ow", "s",
	                          "ae",  "b", "er", "w", "ih", "sh", "ao", "l",  "ey", "sil" }) {
		const int64_t d = 2'000'000; // 200 ms
		labels.push_back({ at, at + d, name });
		at += d;
	}
	return labels;
}

Setup makeSetup()
{
	Setup s;
	const std::vector<Label> labels = phones();
	const int count = static_cast<int>(static_cast<double>(labels.back().end) * 1e-7 * kFps);
	TalkingFace face(TalkingFaceOptions{}, 7);
	face.plan(labels, count);
	std::vector<cv::Mat> trainImages;
	std::vector<ShapeVector> trainShapes;
	std::array<double, 2 * TalkingFace::kNumPoints> lm{};
	cv::Mat bgr;
	for (int i = 0; i < count; ++i) {
		face.render(i, bgr, std::span<double, 2 * TalkingFace::kNumPoints>(lm));
		const ShapeVector shape =
		        Eigen::Map<const Eigen::VectorXd>(lm.data(), 2 * TalkingFace::kNumPoints);
		// Every other frame trains (up to kTrainFrames); the rest are for timing.
		if (i % 2 == 0 && static_cast<int>(trainImages.size()) < kTrainFrames) {
			trainImages.push_back(bgr.clone());
			trainShapes.push_back(shape);
		} else {
			s.frames.push_back(bgr.clone());
			s.shapes.push_back(shape);
		}
	}
	Result<FaceModel> model = FaceModel::train(trainImages, trainShapes);
	if (!model) {
		s.error = model.error().message();
		return s;
	}
	s.model = std::move(*model);
	return s;
}

const Setup &setup()
{
	static const Setup s = [] {
		cv::setNumThreads(1);
		return makeSetup();
	}();
	return s;
}

// The true shape moved as a fit from the previous frame would start: 3 px right,
// 2 px up, 3% larger.
ShapeVector perturbed(const ShapeVector &shape)
{
	const Eigen::Vector2d c = shapeCentroid(shape);
	ShapeVector s = shape;
	for (Eigen::Index i = 0; i < s.size() / 2; ++i) {
		s[2 * i] = c.x() + 1.03 * (s[2 * i] - c.x()) + 3;
		s[2 * i + 1] = c.y() + 1.03 * (s[2 * i + 1] - c.y()) - 2;
	}
	return s;
}

bool ready(benchmark::State &state)
{
	if (!setup().error.empty()) {
		state.SkipWithError(("training the synthetic model: " + setup().error).c_str());
		return false;
	}
	return true;
}

// The fitter's sampling: grey float image, finest level's reference frame.
void BM_WarpToReferenceGrey(benchmark::State &state)
{
	if (!ready(state))
		return;
	const Setup &s = setup();
	const FitLevel &level = s.model.fitLevels().front();
	const PiecewiseAffineWarp &warp = level.warp;
	cv::Mat grey;
	toGreyFloat(s.frames.front(), grey);
	std::vector<float> out(static_cast<size_t>(warp.numPixels()));
	// The fitter's mesh: the landmarks and the ring outside them.
	const ShapeVector mesh = level.border.extended(s.shapes.front());
	for (auto _ : state) {
		warp.warpToReference(grey, mesh, out.data());
		benchmark::DoNotOptimize(out.data());
		benchmark::ClobberMemory();
	}
	state.counters["pixels"] = warp.numPixels();
	state.SetItemsProcessed(state.iterations() * warp.numPixels());
}
BENCHMARK(BM_WarpToReferenceGrey);

// Encoding's sampling: the colour image, the RGB model's reference frame.
void BM_WarpToReferenceColour(benchmark::State &state)
{
	if (!ready(state))
		return;
	const Setup &s = setup();
	const PiecewiseAffineWarp &warp = s.model.warp();
	std::vector<float> out(static_cast<size_t>(warp.numPixels()) * 3);
	for (auto _ : state) {
		warp.warpToReference(s.frames.front(), s.shapes.front(), out.data());
		benchmark::DoNotOptimize(out.data());
		benchmark::ClobberMemory();
	}
	state.counters["pixels"] = warp.numPixels();
	state.SetItemsProcessed(state.iterations() * warp.numPixels());
}
BENCHMARK(BM_WarpToReferenceColour);

// The shape model an algorithm fits with (map-project-out: the prior one).
template <typename Algorithm>
const ShapeModel &shapeFor(const FaceModel &model)
{
	if constexpr (std::is_same_v<Algorithm, MapProjectOutInverseCompositional>)
		return model.priorShape();
	else
		return model.shape();
}

// One Gauss-Newton step of a fitting algorithm on the finest level.
template <typename Algorithm>
void iteration(benchmark::State &state)
{
	if (!ready(state))
		return;
	const Setup &s = setup();
	Algorithm algorithm(shapeFor<Algorithm>(s.model), s.model.fitLevels().front());
	cv::Mat grey;
	toGreyFloat(s.frames.front(), grey);
	const ShapeVector start = perturbed(s.shapes.front());
	ShapeVector shape = start;
	for (auto _ : state) {
		shape = start; // 136 doubles: negligible beside the step
		const LevelFit f = algorithm.fit(grey, shape, 1, 0.0);
		benchmark::DoNotOptimize(f.residual);
	}
	state.counters["params"] = algorithm.numParams();
}

// A whole finest-level fit from a perturbed start (as tracking from the previous
// frame), at the tracker's default iteration limit and tolerance.
template <typename Algorithm>
void wholeFit(benchmark::State &state)
{
	if (!ready(state))
		return;
	const Setup &s = setup();
	Algorithm algorithm(shapeFor<Algorithm>(s.model), s.model.fitLevels().front());
	cv::Mat grey;
	toGreyFloat(s.frames.front(), grey);
	const ShapeVector start = perturbed(s.shapes.front());
	const FitOptions options;
	ShapeVector shape = start;
	int64_t iterations = 0;
	for (auto _ : state) {
		shape = start;
		const LevelFit f =
		        algorithm.fit(grey, shape, options.maxIterations, options.tolerance);
		iterations += f.iterations;
		benchmark::DoNotOptimize(f.residual);
	}
	state.counters["iterations_per_fit"] =
	        static_cast<double>(iterations) / static_cast<double>(state.iterations());
}

void BM_ProjectOutIteration(benchmark::State &state)
{
	iteration<ProjectOutInverseCompositional>(state);
}
BENCHMARK(BM_ProjectOutIteration);

void BM_ProjectOutFit(benchmark::State &state)
{
	wholeFit<ProjectOutInverseCompositional>(state);
}
BENCHMARK(BM_ProjectOutFit);

// The maximum a posteriori variant, the tracker's default, on the prior shape
// model's modes: its cost beside project-out's.
void BM_MapProjectOutIteration(benchmark::State &state)
{
	iteration<MapProjectOutInverseCompositional>(state);
}
BENCHMARK(BM_MapProjectOutIteration);

void BM_MapProjectOutFit(benchmark::State &state)
{
	wholeFit<MapProjectOutInverseCompositional>(state);
}
BENCHMARK(BM_MapProjectOutFit);

// The robust variant (per-triangle Huber weights): its cost beside project-out's.
void BM_RobustProjectOutIteration(benchmark::State &state)
{
	iteration<RobustProjectOutInverseCompositional>(state);
}
BENCHMARK(BM_RobustProjectOutIteration);

void BM_RobustProjectOutFit(benchmark::State &state)
{
	wholeFit<RobustProjectOutInverseCompositional>(state);
}
BENCHMARK(BM_RobustProjectOutFit);

// The alternating algorithm (appearance solved each iteration, the template's
// Jacobian rebuilt from it): its cost beside project-out's.
void BM_AlternatingIteration(benchmark::State &state)
{
	iteration<AlternatingInverseCompositional>(state);
}
BENCHMARK(BM_AlternatingIteration);

void BM_AlternatingFit(benchmark::State &state)
{
	wholeFit<AlternatingInverseCompositional>(state);
}
BENCHMARK(BM_AlternatingFit);

// What the tracker does per frame before fitting: grey conversion and pyramid.
void BM_FitterSetImage(benchmark::State &state)
{
	if (!ready(state))
		return;
	const Setup &s = setup();
	AamFitter fitter(s.model);
	for (auto _ : state)
		fitter.setImage(s.frames.front());
}
BENCHMARK(BM_FitterSetImage);

// The tracker's step without the confidence check: each frame fitted from the
// previous frame's true shape, finest level only (as FaceTracker tracks), with
// the tracker's default algorithm.
void BM_FitterTrackStep(benchmark::State &state)
{
	if (!ready(state))
		return;
	const Setup &s = setup();
	AamFitter fitter(s.model, AamFitter::factoryFor(TrackerOptions{}.algorithm));
	FitOptions options;
	options.coarsestLevel = 0;
	FitResult result;
	size_t k = 1;
	int64_t iterations = 0;
	for (auto _ : state) {
		state.PauseTiming();
		fitter.setImage(s.frames[k]);
		state.ResumeTiming();
		fitter.fit(s.shapes[k - 1], options, result);
		iterations += result.iterations;
		k = k + 1 < s.frames.size() ? k + 1 : 1;
	}
	state.counters["iterations_per_fit"] =
	        static_cast<double>(iterations) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_FitterTrackStep);

// Section 4: landmarks -> (pose, b_s, b_a).
void BM_Encode(benchmark::State &state)
{
	if (!ready(state))
		return;
	const Setup &s = setup();
	std::vector<float> scratch;
	for (auto _ : state) {
		FaceEncoding e = s.model.encode(s.frames.front(), s.shapes.front(), scratch);
		benchmark::DoNotOptimize(e.ba.data());
	}
	state.counters["bs"] = s.model.shape().numParams();
	state.counters["ba"] = s.model.appearance().numParams();
}
BENCHMARK(BM_Encode);

} // namespace
} // namespace th

BENCHMARK_MAIN();
