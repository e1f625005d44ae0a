#include "synth/evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "capture/corpus_layout.h"
#include "platform/htk_label.h"
#include "platform/landmarks_csv.h"
#include "synth/lip_closure.h"
#include "synth/synthesis_baselines.h"
#include "synth/synthesised_face.h"
#include "synth/take_curve.h"
#include "synth/trajectory_metrics.h"
#include "tracking/ibug68.h"

namespace th {

namespace {

// Parameters the averages are taken over: the first three shape parameters,
// where one parameter stands for the talker's articulation, and the same for
// appearance.
constexpr int kLeadingParams = 3;

// The finer sampling the evaluation compares with when the synthesiser samples
// once a frame: 4 samples a frame put one every 10 ms at 25 fps, finer than any
// phone the aligner labels.
constexpr int kFineSamplesPerFrame = 4;

// Figures of one system on one take, or averaged over takes.
struct Scores {
	Eigen::VectorXd shapeRmse, shapeR, shapeGv; // the leading shape parameters
	Eigen::VectorXd appRmse, appR, appGv;       // the leading appearance parameters
	double shapeDtw = 0, appDtw = 0;            // in standard deviations
	double landmarkRmsePx = 0;
	double allShapeRmse = 0, allShapeR = 0; // over every shape parameter
	Eigen::VectorXd allRmse, allR;          // every shape parameter
	std::vector<double> bilabialMinima;     // per /p b m/ of the take (iBUG 68 only)
};

bool hasInnerLips(const FaceModel &model)
{
	return model.pointScheme() == "ibug68" && model.shape().numPoints() == ibug68::kNumPoints;
}

struct Evaluator {
	const Codebook &codebook;
	SynthesisedFace &renderer;
	Eigen::VectorXd sd; // per dimension over the codebook's frames
	int ts = 0, ta = 0, ks = 0, ka = 0;
	bool lips = false; // the markup has inner lips to measure closure on
	ShapeVector points;
	std::vector<double> aperture;

	// The aperture of every frame of `s`, under the renderer's pose.
	const std::vector<double> &apertures(const Synthesis &s)
	{
		aperture.resize(s.frames());
		for (size_t f = 0; f < s.frames(); ++f) {
			renderer.landmarks(s, f, points);
			aperture[f] = innerLipAperture(
			        { points.data(), static_cast<size_t>(points.size()) });
		}
		return aperture;
	}

	double landmarkRmse(const Synthesis &s, const Synthesis &original)
	{
		double sum = 0;
		size_t n = 0;
		ShapeVector a, b;
		for (size_t f = 0; f < s.frames(); ++f) {
			renderer.landmarks(s, f, a);
			renderer.landmarks(original, f, b);
			sum += (a - b).squaredNorm();
			n += static_cast<size_t>(a.size() / 2);
		}
		return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
	}

	Scores score(const Synthesis &s, const Synthesis &original, std::span<const Label> labels)
	{
		Scores out;
		if (lips)
			out.bilabialMinima = bilabialMinimumApertures(labels, apertures(s), s.fps);
		const Eigen::MatrixXd &x = original.params;
		const Eigen::MatrixXd &y = s.params;
		ParameterScores shape =
		        compareParameters(x.leftCols(ks), y.leftCols(ks), sd.head(ks));
		ParameterScores app = compareParameters(x.middleCols(ts, ka), y.middleCols(ts, ka),
		                                        sd.segment(ts, ka));
		ParameterScores all =
		        compareParameters(x.leftCols(ts), y.leftCols(ts), sd.head(ts));
		out.shapeRmse = shape.rmse;
		out.shapeR = shape.r;
		out.shapeGv = shape.gvRatio;
		out.appRmse = app.rmse;
		out.appR = app.r;
		out.appGv = app.gvRatio;
		out.allShapeRmse = all.rmse.mean();
		out.allShapeR = all.r.mean();
		out.allRmse = all.rmse;
		out.allR = all.r;
		// DTW in standard deviations, so the parameters weigh alike.
		const Eigen::MatrixXd xs = x.leftCols(ks) * sd.head(ks).cwiseInverse().asDiagonal();
		const Eigen::MatrixXd ys = y.leftCols(ks) * sd.head(ks).cwiseInverse().asDiagonal();
		const Eigen::MatrixXd xa =
		        x.middleCols(ts, ka) * sd.segment(ts, ka).cwiseInverse().asDiagonal();
		const Eigen::MatrixXd ya =
		        y.middleCols(ts, ka) * sd.segment(ts, ka).cwiseInverse().asDiagonal();
		out.shapeDtw = dtwCost(xs, ys);
		out.appDtw = ka > 0 ? dtwCost(xa, ya) : 0.0;
		out.landmarkRmsePx = landmarkRmse(s, original);
		return out;
	}
};

LipClosureFigures closureFigures(const std::vector<double> &minima, double closedBelow)
{
	LipClosureFigures f;
	double sum = 0;
	size_t closed = 0;
	for (double m : minima)
		if (std::isfinite(m)) {
			++f.phones;
			sum += m;
			closed += m < closedBelow ? 1 : 0;
		}
	const double nan = std::numeric_limits<double>::quiet_NaN();
	f.minimumPx = f.phones ? sum / static_cast<double>(f.phones) : nan;
	f.closedShare =
	        f.phones ? static_cast<double>(closed) / static_cast<double>(f.phones) : nan;
	return f;
}

struct Average {
	std::vector<Scores> takes;

	SystemFigures figures(const std::vector<int> &mouth, double closedBelow) const
	{
		auto mean = [&](auto get) {
			Eigen::VectorXd sum;
			std::vector<int> count;
			for (const Scores &s : takes) {
				const Eigen::VectorXd v = get(s);
				if (sum.size() == 0) {
					sum = Eigen::VectorXd::Zero(v.size());
					count.assign(static_cast<size_t>(v.size()), 0);
				}
				for (Eigen::Index i = 0; i < v.size(); ++i)
					if (std::isfinite(v[i])) {
						sum[i] += v[i];
						++count[static_cast<size_t>(i)];
					}
			}
			std::vector<double> out;
			for (Eigen::Index i = 0; i < sum.size(); ++i)
				out.push_back(count[static_cast<size_t>(i)]
				                      ? sum[i] / count[static_cast<size_t>(i)]
				                      : std::numeric_limits<double>::quiet_NaN());
			return out;
		};
		auto scalar = [&](auto get) {
			Eigen::VectorXd v(static_cast<Eigen::Index>(takes.size()));
			for (size_t i = 0; i < takes.size(); ++i)
				v[static_cast<Eigen::Index>(i)] = get(takes[i]);
			return finiteMean(v);
		};
		auto avg = [](const std::vector<double> &v) {
			Eigen::VectorXd e = Eigen::Map<const Eigen::VectorXd>(
			        v.data(), static_cast<Eigen::Index>(v.size()));
			return finiteMean(e);
		};
		SystemFigures f;
		f.shapeRmsePer = mean([](const Scores &s) { return s.shapeRmse; });
		f.shapeRPer = mean([](const Scores &s) { return s.shapeR; });
		f.shapeGvRatioPer = mean([](const Scores &s) { return s.shapeGv; });
		f.appearanceRmsePer = mean([](const Scores &s) { return s.appRmse; });
		f.appearanceRPer = mean([](const Scores &s) { return s.appR; });
		f.appearanceGvRatioPer = mean([](const Scores &s) { return s.appGv; });
		f.shapeRmse = avg(f.shapeRmsePer);
		f.shapeR = avg(f.shapeRPer);
		f.shapeGvRatio = avg(f.shapeGvRatioPer);
		f.shapeDtw = scalar([](const Scores &s) { return s.shapeDtw; });
		f.appearanceRmse = avg(f.appearanceRmsePer);
		f.appearanceR = avg(f.appearanceRPer);
		f.appearanceGvRatio = avg(f.appearanceGvRatioPer);
		f.appearanceDtw = scalar([](const Scores &s) { return s.appDtw; });
		f.landmarkRmsePx = scalar([](const Scores &s) { return s.landmarkRmsePx; });
		f.allShapeRmse = scalar([](const Scores &s) { return s.allShapeRmse; });
		f.allShapeR = scalar([](const Scores &s) { return s.allShapeR; });
		f.mouthShapeRmse = f.mouthShapeR = std::numeric_limits<double>::quiet_NaN();
		if (!mouth.empty()) {
			auto pick = [&](auto get) {
				return scalar([&](const Scores &s) {
					double sum = 0;
					for (int k : mouth)
						sum += get(s)[k];
					return sum / static_cast<double>(mouth.size());
				});
			};
			f.mouthShapeRmse = pick([](const Scores &s) { return s.allRmse; });
			f.mouthShapeR = pick([](const Scores &s) { return s.allR; });
		}
		std::vector<double> minima;
		for (const Scores &s : takes)
			minima.insert(minima.end(), s.bilabialMinima.begin(),
			              s.bilabialMinima.end());
		f.bilabial = closureFigures(minima, closedBelow);
		return f;
	}
};

// The ground truth's aperture in each of `frames` frames (NaN where the take has no
// row for it), each frame first mapped onto `reference` (the model's mean shape
// under the synthesis's pose) by the similarity that fits it best, so that the
// mouth is measured at the synthesis's scale wherever the head was. Empty when the
// take has no landmarks.csv; an error when it cannot be read or has another markup.
Result<std::vector<double>> truthApertures(const Corpus &corpus, const std::string &id,
                                           size_t frames, const ShapeVector &reference)
{
	const fs::path path = corpus.takeDir(id) / corpus_file::kLandmarks;
	std::error_code ec;
	if (!fs::exists(path, ec))
		return std::vector<double>{};
	Result<LandmarkTable> table = readLandmarksCsv(path);
	if (!table)
		return table.error();
	if (2 * static_cast<Eigen::Index>(table->numPoints) != reference.size())
		return Error{ ErrorCode::InvalidArgument,
			      path.string() + ": " + std::to_string(table->numPoints) +
			              " points a frame, the face model has " +
			              std::to_string(reference.size() / 2) };
	std::vector<double> out(frames, std::numeric_limits<double>::quiet_NaN());
	ShapeVector shape(reference.size());
	for (size_t r = 0; r < table->rows(); ++r) {
		const int64_t f = table->frame[r];
		if (f < 0 || static_cast<size_t>(f) >= frames)
			continue;
		std::copy_n(table->row(r), shape.size(), shape.data());
		const ShapeVector aligned = alignSimilarity(shape, reference).apply(shape);
		out[static_cast<size_t>(f)] =
		        innerLipAperture({ aligned.data(), static_cast<size_t>(aligned.size()) });
	}
	return out;
}

TakeFigures takeFigures(const Scores &s)
{
	return { finiteMean(s.shapeRmse), finiteMean(s.shapeR), finiteMean(s.appRmse),
		 finiteMean(s.appR), s.landmarkRmsePx };
}

// Where each shape mode moves the face, for the iBUG 68-point markup: the share
// of its (unit) eigenvector on the jaw line and mouth, the eyes, and the rest
// (brows, nose). Tells articulation from blinks in the figures; empty for another
// markup.
std::vector<ShapeModeRegion> shapeModeRegions(const FaceModel &model, std::vector<int> &mouth)
{
	std::vector<ShapeModeRegion> out;
	mouth.clear();
	const ShapeModel &shape = model.shape();
	if (!hasInnerLips(model))
		return out;
	for (int k = 0; k < shape.numParams(); ++k) {
		double jawMouth = 0, eyes = 0, rest = 0;
		for (int i = 0; i < 68; ++i) {
			const double e = std::pow(shape.components()(2 * i, k), 2) +
			                 std::pow(shape.components()(2 * i + 1, k), 2);
			if (ibug68::isJawOrMouth(i))
				jawMouth += e;
			else if (ibug68::isEye(i))
				eyes += e;
			else
				rest += e;
		}
		out.push_back({ k, jawMouth, eyes, rest });
		if (jawMouth >= 0.5)
			mouth.push_back(k);
	}
	return out;
}

// Figure 1 of the paper: the first shape and the first appearance parameter of an
// original sequence (solid) and its synthetic equivalent (dashed).
cv::Mat figureOne(const Synthesis &original, const Synthesis &synthetic,
                  const std::vector<SynthesisedPhone> &phones, int shapeParams,
                  const std::string &title)
{
	const int width = 1000, panel = 260, margin = 50, top = 40;
	cv::Mat img(top + 2 * panel + 2 * margin + 20, width, CV_8UC3, cv::Scalar(255, 255, 255));
	const double duration =
	        original.times.empty() ? 1 : original.times.back() + 1 / original.fps;
	const int x0 = 70, x1 = width - 20;
	auto px = [&](double t) { return x0 + static_cast<int>((x1 - x0) * t / duration); };
	cv::putText(img, title, { x0, 28 }, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
	            cv::LINE_AA);
	const char *names[2] = { "first shape parameter", "first appearance parameter" };
	for (int p = 0; p < 2; ++p) {
		const Eigen::Index col = p == 0 ? 0 : shapeParams;
		if (col >= original.params.cols())
			continue;
		const int y0 = top + p * (panel + margin) + 10, y1 = y0 + panel;
		const Eigen::VectorXd a = original.params.col(col), b = synthetic.params.col(col);
		double lo = std::min(a.minCoeff(), b.minCoeff()),
		       hi = std::max(a.maxCoeff(), b.maxCoeff());
		if (!(hi > lo))
			hi = lo + 1;
		const double pad = 0.05 * (hi - lo);
		lo -= pad;
		hi += pad;
		auto py = [&](double v) {
			return y1 - static_cast<int>((y1 - y0) * (v - lo) / (hi - lo));
		};
		cv::rectangle(img, { x0, y0 }, { x1, y1 }, cv::Scalar(0, 0, 0), 1);
		if (lo < 0 && hi > 0)
			cv::line(img, { x0, py(0) }, { x1, py(0) }, cv::Scalar(200, 200, 200), 1);
		// Phone boundaries and names along the top of the panel.
		for (size_t k = 0; k < phones.size(); ++k) {
			const int x = px(phones[k].target.start);
			cv::line(img, { x, y0 }, { x, y0 + 6 }, cv::Scalar(150, 150, 150), 1);
			// Two rows of names, so that short phones do not overprint.
			if (p == 0)
				cv::putText(img, std::string(phoneName(phones[k].target.phone)),
				            { x + 1, y0 + 16 + 12 * static_cast<int>(k % 2) },
				            cv::FONT_HERSHEY_PLAIN, 0.8, cv::Scalar(120, 120, 120),
				            1);
		}
		cv::putText(img, names[p], { x0, y1 + 18 }, cv::FONT_HERSHEY_SIMPLEX, 0.5,
		            cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
		char range[64];
		std::snprintf(range, sizeof(range), "%.3g", hi);
		cv::putText(img, range, { 4, y0 + 12 }, cv::FONT_HERSHEY_PLAIN, 0.9,
		            cv::Scalar(0, 0, 0));
		std::snprintf(range, sizeof(range), "%.3g", lo);
		cv::putText(img, range, { 4, y1 }, cv::FONT_HERSHEY_PLAIN, 0.9,
		            cv::Scalar(0, 0, 0));
		for (size_t f = 1; f < original.frames(); ++f) {
			const cv::Point pa{ px(original.times[f - 1]),
				            py(a[static_cast<Eigen::Index>(f - 1)]) };
			const cv::Point pb{ px(original.times[f]),
				            py(a[static_cast<Eigen::Index>(f)]) };
			cv::line(img, pa, pb, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
		}
		// Dashed: the synthetic curve drawn in 6 px dashes with 4 px gaps.
		double run = 0;
		for (size_t f = 1; f < synthetic.frames(); ++f) {
			const cv::Point2d pa(px(synthetic.times[f - 1]),
			                     py(b[static_cast<Eigen::Index>(f - 1)]));
			const cv::Point2d pb(px(synthetic.times[f]),
			                     py(b[static_cast<Eigen::Index>(f)]));
			const double len = std::hypot(pb.x - pa.x, pb.y - pa.y);
			for (double d = 0; d < len; d += 1) {
				const double e = std::min(d + 1, len);
				if (std::fmod(run + d, 10.0) < 6.0)
					cv::line(img, pa + (pb - pa) * (d / len),
					         pa + (pb - pa) * (e / len), cv::Scalar(0, 0, 220),
					         2, cv::LINE_AA);
			}
			run += len;
		}
	}
	cv::putText(img, "original: solid black   synthetic: dashed red   time (s) left to right",
	            { x0, img.rows - 12 }, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60),
	            1, cv::LINE_AA);
	return img;
}

} // namespace

Result<Eigen::MatrixXd> trackedTrajectoryAt(const Corpus &corpus, const std::string &id,
                                            const CodebookOptions &options, const FaceModel &model,
                                            const std::vector<double> &times)
{
	Result<TakeCurve> take =
	        loadTakeCurve(corpus, model, id, options.paramsName, options.minConfidence);
	if (!take)
		return take.error();
	if (take->values.rows() == 0)
		return Error{ ErrorCode::NotFound,
			      "take " + id + ": no frame of " + options.paramsName +
			              " is confident enough to compare with (the tracker lost the "
			              "face throughout)" };
	const Eigen::Index dims = take->values.cols();
	Eigen::MatrixXd out(static_cast<Eigen::Index>(times.size()), dims);
	std::vector<double> row(static_cast<size_t>(dims));
	for (size_t f = 0; f < times.size(); ++f) {
		take->curve.evaluate(times[f], row);
		out.row(static_cast<Eigen::Index>(f)) =
		        Eigen::Map<const Eigen::RowVectorXd>(row.data(), dims);
	}
	return out;
}

std::vector<size_t> heldOutIndices(size_t n, size_t k, size_t shift)
{
	std::vector<size_t> out;
	for (size_t i = 0; i < k; ++i)
		out.push_back((std::min(n - 1, (2 * i + 1) * n / (2 * k)) + shift) % n);
	return out;
}

Result<HeldOutSplit> splitHeldOut(const Corpus &corpus, int holdout, int shift)
{
	const std::vector<std::string> &all = corpus.info().takes;
	if (holdout < 1 || static_cast<size_t>(holdout) >= all.size())
		return Error{ ErrorCode::InvalidArgument,
			      "--holdout must be at least 1 and leave takes for the codebook (the "
			      "corpus has " +
			              std::to_string(all.size()) + ")" };
	std::vector<bool> isHeld(all.size(), false);
	for (size_t i : heldOutIndices(all.size(), static_cast<size_t>(holdout),
	                               static_cast<size_t>(std::max(0, shift))))
		isHeld[i] = true;
	HeldOutSplit out;
	for (size_t i = 0; i < all.size(); ++i)
		(isHeld[i] ? out.heldOut : out.training).push_back(all[i]);
	return out;
}

Result<SynthesisEvaluation> evaluateSynthesis(const Corpus &corpus, const FaceModel &model,
                                              const SynthesisEvaluationOptions &options)
{
	Result<HeldOutSplit> split = splitHeldOut(corpus, options.holdout, options.holdoutShift);
	if (!split)
		return split.error();
	SynthesisEvaluation out;
	out.heldOut = std::move(split->heldOut);
	const std::vector<std::string> &training = split->training;

	// The codebook without the held-out takes.
	const auto t0 = std::chrono::steady_clock::now();
	Result<Codebook> codebook = Codebook::build(corpus, model, training, options.codebook);
	if (!codebook)
		return codebook.error();
	out.codebookBuildSeconds =
	        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	out.codebookTakes = codebook->takes().size();
	out.codebookSegments = codebook->segments().size();

	Result<Synthesiser> synth = Synthesiser::create(*codebook, options.synthesis);
	if (!synth)
		return synth.error();
	out.fps = synth->fps();
	Result<PhoneMeanBaseline> phoneMean =
	        PhoneMeanBaseline::create(*codebook, options.synthesis.fps);
	if (!phoneMean)
		return phoneMean.error();
	Result<SingleUnitBaseline> single = SingleUnitBaseline::create(
	        *codebook, options.synthesis.context, options.synthesis.fps);
	if (!single)
		return single.error();
	Result<SynthesisedFace> renderer = SynthesisedFace::create(model, *codebook);
	if (!renderer)
		return renderer.error();

	// The variants: the synthesiser with one step changed.
	struct Variant {
		Synthesiser synthesiser;
		Average average;
	};
	std::vector<Variant> variants;
	auto addVariant = [&](const char *name, auto change) -> Status {
		SynthesisOptions o = options.synthesis;
		change(o);
		Result<Synthesiser> v = Synthesiser::create(*codebook, o);
		if (!v)
			return v.error();
		variants.push_back({ std::move(*v), {} });
		out.variants.push_back({ name, o, {} });
		return {};
	};
	const bool fine = options.synthesis.samplesPerFrame > 1;
	for (Status st :
	     { addVariant("single_unit_smoothed", [](SynthesisOptions &o) { o.units = 1; }),
	       addVariant("unsmoothed", [](SynthesisOptions &o) { o.smoothingHz = 0; }),
	       addVariant(fine ? "frame_rate_sampling" : "fine_sampling",
	                  [fine](SynthesisOptions &o) {
		                  o.samplesPerFrame = fine ? 1 : kFineSamplesPerFrame;
	                  }),
	       addVariant("equal_weights", [](SynthesisOptions &o) { o.closureWeight = 1; }) })
		if (!st)
			return st.error();

	Evaluator ev{ *codebook,
		      *renderer,
		      codebook->stdDev(),
		      codebook->shapeParams(),
		      codebook->appearanceParams(),
		      0,
		      0,
		      hasInnerLips(model),
		      {},
		      {} };
	ev.ks = std::min(kLeadingParams, ev.ts);
	ev.ka = std::min(kLeadingParams, ev.ta);
	for (Eigen::Index i = 0; i < ev.sd.size(); ++i)
		if (!(ev.sd[i] > 0))
			ev.sd[i] = 1;
	const ShapeVector reference = renderer->pose().apply(model.shape().mean());
	std::vector<double> truthMinima, trackedMinima;
	double truthSum = 0, trackedSum = 0;
	size_t truthFrames = 0, trackedFrames = 0;
	auto addUp = [](const std::vector<double> &a, double &sum, size_t &n) {
		for (double x : a)
			if (std::isfinite(x)) {
				sum += x;
				++n;
			}
	};
	out.shapeParamsAveraged = ev.ks;
	out.appearanceParamsAveraged = ev.ka;

	Average synthAvg, meanAvg, singleAvg;
	double spokenSeconds = 0;
	const std::string plotTake =
	        options.plotTake.empty() ? out.heldOut.front() : options.plotTake;
	bool plotted = false;
	for (const std::string &id : out.heldOut) {
		Result<std::vector<Label>> labels =
		        readHtkLabels(corpus.takeDir(id) / options.codebook.labelsName);
		if (!labels)
			return labels.error();
		Result<TakeInfo> info = corpus.readTake(id);
		if (!info)
			return info.error();
		Synthesis s, m, u;
		const auto ts0 = std::chrono::steady_clock::now();
		Status st = synth->synthesise(*labels, s, info->frameCount);
		out.synthesisSeconds +=
		        std::chrono::duration<double>(std::chrono::steady_clock::now() - ts0)
		                .count();
		spokenSeconds += s.duration();
		if (st)
			st = phoneMean->synthesise(*labels, m, info->frameCount);
		if (st)
			st = single->synthesise(*labels, u, info->frameCount);
		if (!st)
			return st.error().withContext("take " + id);
		Result<Eigen::MatrixXd> orig =
		        trackedTrajectoryAt(corpus, id, options.codebook, model, s.times);
		if (!orig)
			return orig.error();
		Synthesis original = s;
		original.params = std::move(*orig);

		const Scores a = ev.score(s, original, *labels), b = ev.score(m, original, *labels),
		             c = ev.score(u, original, *labels);
		for (Variant &v : variants) {
			Synthesis vs;
			if (Status vst = v.synthesiser.synthesise(*labels, vs, info->frameCount);
			    !vst)
				return vst.error().withContext("take " + id);
			v.average.takes.push_back(ev.score(vs, original, *labels));
		}
		if (ev.lips) {
			const std::vector<double> &tracked = ev.apertures(original);
			addUp(tracked, trackedSum, trackedFrames);
			const std::vector<double> t =
			        bilabialMinimumApertures(*labels, tracked, original.fps);
			trackedMinima.insert(trackedMinima.end(), t.begin(), t.end());
			Result<std::vector<double>> truth =
			        truthApertures(corpus, id, original.frames(), reference);
			if (!truth)
				return truth.error();
			if (!truth->empty()) {
				addUp(*truth, truthSum, truthFrames);
				const std::vector<double> g =
				        bilabialMinimumApertures(*labels, *truth, original.fps);
				truthMinima.insert(truthMinima.end(), g.begin(), g.end());
			}
		}
		synthAvg.takes.push_back(a);
		meanAvg.takes.push_back(b);
		singleAvg.takes.push_back(c);
		out.perTake.push_back(
		        { id, s.frames(), takeFigures(a), takeFigures(b), takeFigures(c) });
		if (options.plot && id == plotTake) {
			out.figure = figureOne(original, s, s.phones, s.shapeParams,
			                       "take " + id + ": \"" + info->transcript + "\"");
			plotted = true;
		}
	}
	if (options.plot && !plotted)
		return Error{ ErrorCode::InvalidArgument,
			      "--plot-take " + plotTake + " is not a held-out take" };

	out.shapeModes = shapeModeRegions(model, out.mouthShapeModes);
	// A tenth of the talker's mean aperture: the lips as good as together.
	out.closedBelowPx = 0.1 * (truthFrames     ? truthSum / static_cast<double>(truthFrames)
	                           : trackedFrames ? trackedSum / static_cast<double>(trackedFrames)
	                                           : 0.0);
	out.truthBilabial = closureFigures(truthMinima, out.closedBelowPx);
	out.trackedBilabial = closureFigures(trackedMinima, out.closedBelowPx);
	out.synth = synthAvg.figures(out.mouthShapeModes, out.closedBelowPx);
	out.phoneMean = meanAvg.figures(out.mouthShapeModes, out.closedBelowPx);
	out.singleUnit = singleAvg.figures(out.mouthShapeModes, out.closedBelowPx);
	for (size_t i = 0; i < variants.size(); ++i)
		out.variants[i].figures =
		        variants[i].average.figures(out.mouthShapeModes, out.closedBelowPx);
	out.realtimeFactor = out.synthesisSeconds > 0 ? spokenSeconds / out.synthesisSeconds : 0.0;
	return out;
}

} // namespace th
