// tracking_bench: the tracker's speed, and its accuracy, against OpenCV contrib's
// FacemarkAAM and dlib's shape predictor, in one single-threaded run over the same
// frames of the FGNET talking-face video (../shared/data/franck). Prints one JSON
// object to stdout (and to --json FILE). Exit 77: the data is absent (skipped).
//
// The training set is the one `talkinghead eval track --video` uses: 30 frames
// picked among the annotated frames 0-999 by selectCoveringFrames over their
// frameDescriptor, the .pts coordinates halved (they were made at 720x576), the
// FGNET markup (not iBUG), errors as mean point distance over the distance of
// points 31 and 36 (the eye centres), on annotated frames not trained on.
// Every fitting algorithm runs on both fitting features, grey levels and image
// gradient orientations (`algorithms` in the JSON; "+igo" for the latter), and
// project-out once more without the ring the fitter's mesh adds outside the
// outline ("project-out-ringless"). "ours" is the default tracker, with
// map-project-out; the fit alone is timed for it and for project-out, side by
// side.

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/face/facemarkAAM.hpp>

#include "capture/source_factory.h"
#include "platform/file.h"
#include "platform/pts.h"
#include "tracking/aam_fitter.h"
#include "tracking/annotated_frames.h"
#include "tracking/face_detector.h"
#include "tracking/face_model.h"
#include "tracking/face_tracker.h"
#include "tracking/frame_selection.h"
#include "tracking/landmark_predictor.h"
#include "tracking/training_set.h"

namespace th {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitSkipped = 77; // CTest's and automake's "skipped"

// FGNET markup (data/README.md): the eye centres, whose distance is the IOD.
constexpr int kIodA = 31;
constexpr int kIodB = 36;
constexpr int kPoints = 68;

using Clock = std::chrono::steady_clock;

struct Args {
	std::string data; // the shared data folder (holds franck/)
	std::string json;
	int frames = 1000;
	int warmup = 10;
	int trainCount = 30;
};

int fail(const std::string &message, int code = kExitFailure)
{
	std::fprintf(stderr, "tracking_bench: %s\n", message.c_str());
	return code;
}

// The thread's CPU time: on a machine shared with other work the wall time
// includes waiting for a core, the CPU time does not (both are reported).
double threadCpuMs()
{
	timespec ts{};
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double meanOf(const std::vector<double> &v)
{
	double s = 0;
	for (double x : v)
		s += x;
	return v.empty() ? 0 : s / static_cast<double>(v.size());
}

double medianOf(std::vector<double> v)
{
	if (v.empty())
		return 0;
	const size_t k = v.size() / 2;
	std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
	if (v.size() % 2)
		return v[k];
	return 0.5 * (v[k] + *std::max_element(v.begin(), v.begin() + static_cast<long>(k)));
}

// Per-frame times of one method (milliseconds): wall (steady_clock) and CPU.
struct Times {
	std::vector<double> ms, cpuMs;
	Clock::time_point wall0;
	double cpu0 = 0;

	void start()
	{
		cpu0 = threadCpuMs();
		wall0 = Clock::now();
	}
	// Ends the interval begun by start(); kept only when `keep` (past the warm-up).
	void stop(bool keep)
	{
		const Clock::time_point wall1 = Clock::now();
		const double cpu1 = threadCpuMs();
		if (!keep)
			return;
		ms.push_back(std::chrono::duration<double, std::milli>(wall1 - wall0).count());
		cpuMs.push_back(cpu1 - cpu0);
	}
	double mean() const { return meanOf(ms); }
	double median() const { return medianOf(ms); }
	double cpuMean() const { return meanOf(cpuMs); }
	double cpuMedian() const { return medianOf(cpuMs); }
};

struct Errors {
	std::vector<double> e;
	void add(double v) { e.push_back(v); }
	double mean() const { return meanOf(e); }
	double median() const { return medianOf(e); }
};

// Points of the FGNET markup that dlib's iBUG 300-W markup also places, each as
// the mean of one or more iBUG points. Only points whose meaning is the same in
// both schemes: the eye centres (FGNET marks the pupil; iBUG rings the eye with
// six points whose mean is its centre), the eye corners and the mouth corners.
// Contour points (jaw, brows, lips, nose) slide along their curves differently in
// the two schemes and are left out. The per-point errors in the JSON
// (dlib_point_error_iod) show that the correspondence holds.
struct MappedPoint {
	const char *name;
	int fgnet;
	int ibugFirst, ibugLast; // mean of iBUG points [first, last]
};
constexpr std::array<MappedPoint, 8> kMapped{ {
	{ "eye_centre_image_left", 31, 36, 41 },
	{ "eye_centre_image_right", 36, 42, 47 },
	{ "eye_outer_corner_image_left", 27, 36, 36 },
	{ "eye_inner_corner_image_left", 29, 39, 39 },
	{ "eye_inner_corner_image_right", 34, 42, 42 },
	{ "eye_outer_corner_image_right", 32, 45, 45 },
	{ "mouth_corner_image_left", 48, 48, 48 },
	{ "mouth_corner_image_right", 54, 54, 54 },
} };

cv::Point2d point(const ShapeVector &s, int i)
{
	return { s[2 * i], s[2 * i + 1] };
}

cv::Point2d mappedIbug(const ShapeVector &ibug, const MappedPoint &m)
{
	cv::Point2d p(0, 0);
	for (int i = m.ibugFirst; i <= m.ibugLast; ++i)
		p += point(ibug, i);
	return p / (m.ibugLast - m.ibugFirst + 1);
}

double iod(const ShapeVector &truth)
{
	return cv::norm(point(truth, kIodA) - point(truth, kIodB));
}

double meanError(const ShapeVector &a, const ShapeVector &truth)
{
	double s = 0;
	for (int i = 0; i < kPoints; ++i)
		s += cv::norm(point(a, i) - point(truth, i));
	return s / kPoints / iod(truth);
}

// The same-markup shapes (ours, FacemarkAAM) on the mapped points only.
double mappedError(const ShapeVector &a, const ShapeVector &truth)
{
	double s = 0;
	for (const MappedPoint &m : kMapped)
		s += cv::norm(point(a, m.fgnet) - point(truth, m.fgnet));
	return s / static_cast<double>(kMapped.size()) / iod(truth);
}

// dlib's iBUG shape on the mapped points, after removing one global shift.
double dlibError(const ShapeVector &ibug, const ShapeVector &truth, cv::Point2d shift)
{
	double s = 0;
	for (const MappedPoint &m : kMapped)
		s += cv::norm(mappedIbug(ibug, m) + shift - point(truth, m.fgnet));
	return s / static_cast<double>(kMapped.size()) / iod(truth);
}

std::vector<cv::Point2f> toPoints(const ShapeVector &s)
{
	std::vector<cv::Point2f> p(static_cast<size_t>(s.size() / 2));
	for (size_t i = 0; i < p.size(); ++i)
		p[i] = { static_cast<float>(s[2 * static_cast<Eigen::Index>(i)]),
			 static_cast<float>(s[2 * static_cast<Eigen::Index>(i) + 1]) };
	return p;
}

ShapeVector toShape(const cv::Mat &points) // CV_32FC2, one point per element
{
	ShapeVector s(2 * static_cast<Eigen::Index>(points.total()));
	const cv::Mat p = points.reshape(2, static_cast<int>(points.total()));
	for (int i = 0; i < p.rows; ++i) {
		s[2 * i] = static_cast<double>(p.at<cv::Vec2f>(i)[0]);
		s[2 * i + 1] = static_cast<double>(p.at<cv::Vec2f>(i)[1]);
	}
	return s;
}

// FacemarkAAM's fit ignores the face rectangles it is given: where it starts is
// the mean shape s0 (centred on the origin, training pixels) under the Config's
// rotation R, scale and translation t, x = scale * R * s0 + t. This places the
// bounding box of s0 on `box`, upright, as a detector's box would.
struct AamStart {
	cv::Rect2d s0Box;

	cv::face::FacemarkAAM::Config config(const FaceBox &box) const
	{
		const double scale = 0.5 * (box.width / s0Box.width + box.height / s0Box.height);
		const cv::Point2d c(box.x + box.width / 2 - scale * (s0Box.x + s0Box.width / 2),
		                    box.y + box.height / 2 - scale * (s0Box.y + s0Box.height / 2));
		return { cv::Mat::eye(2, 2, CV_32F), cv::Point2f(c), static_cast<float>(scale), 0 };
	}
};

bool plausibleBox(const FaceBox &b, const cv::Size &image)
{
	return std::isfinite(b.x) && std::isfinite(b.y) && b.width > 8 && b.height > 8 &&
	       b.width < 4 * image.width && b.height < 4 * image.height;
}

int run(const Args &args)
{
	// Single-threaded: OpenCV's own parallel loops off (dlib and Eigen run on one
	// thread here; Debian's reference BLAS has no threads).
	cv::setNumThreads(1);
	if (args.frames <= args.warmup)
		return fail("--frames must exceed --warmup: no frame would be timed", kExitUsage);

	fs::path root = args.data;
	if (root.empty()) {
		const char *env = std::getenv("TH_DATA_DIR");
		root = env ? fs::path(env) : fs::path(TH_SOURCE_DIR) / ".." / "shared" / "data";
	}
	const fs::path video = root / "franck" / "franck.webm";
	const fs::path points = root / "franck" / "points-dev";
	std::error_code ec;
	if (!fs::is_regular_file(video, ec) || !fs::is_directory(points, ec)) {
		std::fprintf(
		        stderr,
		        "tracking_bench: skipped: %s or %s not found; set TH_DATA_DIR (or --data) "
		        "to the shared data folder\n",
		        video.string().c_str(), points.string().c_str());
		return kExitSkipped;
	}

	// Ground truth, in the pixels of the 360x288 video; the training frames
	// chosen as `eval track` chooses them.
	Result<AnnotatedFrames> annotated = readAnnotatedFrames(points, 0.5);
	if (!annotated)
		return fail(annotated.error().message());
	const AnnotatedFrames &truth = *annotated;
	if (truth.begin()->second.size() != 2 * kPoints)
		return fail(points.string() + ": " +
		            std::to_string(truth.begin()->second.size() / 2) +
		            " points, the FGNET markup has 68");
	Result<AnnotatedTrainingSet> chosen =
	        chooseAnnotatedTrainingSet(video.string(), truth, args.trainCount);
	if (!chosen)
		return fail(chosen.error().message());
	const std::set<int64_t> &training = chosen->frames;
	const std::vector<cv::Mat> &trainImages = chosen->set.images;
	const std::vector<ShapeVector> &trainShapes = chosen->set.shapes;
	Frame frame;

	// Ours, trained as `eval track` trains it (the detector's box prior included).
	const auto trainOurs0 = Clock::now();
	FaceModelOptions options;
	options.pointScheme = "fgnet68";
	TrainingSet set;
	set.images = trainImages; // cv::Mat headers: the pixels are shared
	set.shapes = trainShapes;
	Result<FaceModel> model = trainFaceModel(set, options, true);
	if (!model)
		return fail(model.error().message());
	const double trainOursS = std::chrono::duration<double>(Clock::now() - trainOurs0).count();
	// The same without the fitter's ring outside the outline (what the
	// default was before it), to measure what the ring costs.
	FaceModelOptions ringless = options;
	ringless.fitBorder = 0;
	Result<FaceModel> ringlessModel = trainFaceModel(set, ringless, true);
	if (!ringlessModel)
		return fail(ringlessModel.error().message());
	// The same with the fitter on image gradient orientations.
	options.fitFeatures.kind = FitFeatureKind::GradientOrientations;
	Result<FaceModel> igoModel = trainFaceModel(set, options, true);
	if (!igoModel)
		return fail(igoModel.error().message());

	// FacemarkAAM on the same frames and landmarks, from memory: addTrainingSample
	// copies the landmarks but keeps only a header of the image, so the images
	// must outlive training(). Default parameters, except that it must neither
	// print (stdout is our JSON) nor save a model file.
	cv::face::FacemarkAAM::Params aamParams;
	aamParams.verbose = false;
	aamParams.save_model = false;
	cv::Ptr<cv::face::FacemarkAAM> aam = cv::face::FacemarkAAM::create(aamParams);
	AamStart aamStart;
	double trainAamS = 0;
	try {
		const auto t0 = Clock::now();
		std::vector<std::vector<cv::Point2f>> samples;
		for (const ShapeVector &s : trainShapes)
			samples.push_back(toPoints(s));
		for (size_t i = 0; i < samples.size(); ++i)
			aam->addTrainingSample(trainImages[i], samples[i]);
		aam->training();
		trainAamS = std::chrono::duration<double>(Clock::now() - t0).count();
		cv::face::FacemarkAAM::Data data;
		aam->getData(&data);
		// The exact extent (cv::boundingRect rounds to whole pixels).
		float x0 = data.s0[0].x, x1 = x0, y0 = data.s0[0].y, y1 = y0;
		for (const cv::Point2f &p : data.s0) {
			x0 = std::min(x0, p.x);
			x1 = std::max(x1, p.x);
			y0 = std::min(y0, p.y);
			y1 = std::max(y1, p.y);
		}
		aamStart.s0Box = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
	} catch (const cv::Exception &e) {
		return fail(std::string("FacemarkAAM training: ") + e.what());
	}

	std::unique_ptr<LandmarkPredictor> predictor;
	{
		Result<std::unique_ptr<LandmarkPredictor>> p = LandmarkPredictor::load();
		if (!p)
			return fail(p.error().message());
		predictor = std::move(*p);
	}

	// dlib's markup is not FGNET's, and the FGNET labels sit ~3.6 px left of the
	// features (data/README.md), which a model trained on them learns but dlib
	// cannot: one global shift, estimated on the training frames (dlib from its own
	// detector's box), is removed before dlib's error is measured.
	cv::Point2d dlibShift(0, 0);
	int shiftSamples = 0;
	{
		std::unique_ptr<DlibFaceDetector> detector = DlibFaceDetector::create(0);
		for (size_t i = 0; i < trainImages.size(); ++i) {
			const std::vector<FaceBox> boxes = detector->detect(trainImages[i]);
			if (boxes.empty())
				continue;
			const ShapeVector ibug = predictor->predict(trainImages[i], boxes.front());
			for (const MappedPoint &m : kMapped)
				dlibShift += point(trainShapes[i], m.fgnet) - mappedIbug(ibug, m);
			++shiftSamples;
		}
		if (shiftSamples > 0)
			dlibShift /= shiftSamples * static_cast<double>(kMapped.size());
	}
	chosen->set.images.clear();

	// The timed run. Every method sees every frame, one after the other, so they
	// share the machine's state; decoding is not timed.
	Result<std::unique_ptr<FrameSource>> src = openFrameSource(video.string());
	if (!src)
		return fail(src.error().message());
	FaceTracker tracker(*model, model->boxPrior() ? DlibFaceDetector::create(0) : nullptr);
	// The fit alone, as FaceTracker runs it from the previous frame: the finest
	// level only (TrackerOptions::track with coarsestLevel clamped to 0).
	AamFitter fitter(*model, AamFitter::factoryFor(TrackerOptions{}.algorithm));
	AamFitter projectOutFitter(*model);
	FitResult projectOutResult;
	FitOptions fitOptions = TrackerOptions{}.track;
	fitOptions.coarsestLevel = 0;
	FitResult fitResult;
	std::unique_ptr<DlibFaceDetector> detector = DlibFaceDetector::create(0);
	// The other fitting algorithms, each a whole tracker of its own on the same
	// frames (the default, map-project-out, is "ours" above).
	struct Variant {
		const char *name;
		std::unique_ptr<FaceTracker> tracker;
		Times t;
		Errors e;
		int64_t reinitialised = 0;
		ShapeVector shape; // this frame's
	};
	std::vector<Variant> variants;
	for (const auto &[name, kind, m] :
	     { std::tuple{ "project-out", FittingAlgorithmKind::ProjectOut, &*model },
	       std::tuple{ "project-out-ringless", FittingAlgorithmKind::ProjectOut,
	                   &*ringlessModel },
	       std::tuple{ "robust-project-out", FittingAlgorithmKind::RobustProjectOut, &*model },
	       std::tuple{ "alternating", FittingAlgorithmKind::Alternating, &*model },
	       std::tuple{ "map-project-out+igo", FittingAlgorithmKind::MapProjectOut, &*igoModel },
	       std::tuple{ "project-out+igo", FittingAlgorithmKind::ProjectOut, &*igoModel },
	       std::tuple{ "robust-project-out+igo", FittingAlgorithmKind::RobustProjectOut,
	                   &*igoModel },
	       std::tuple{ "alternating+igo", FittingAlgorithmKind::Alternating, &*igoModel } }) {
		TrackerOptions o;
		o.algorithm = kind;
		variants.push_back(
		        { name,
		          std::make_unique<FaceTracker>(
		                  *m, m->boxPrior() ? DlibFaceDetector::create(0) : nullptr, o),
		          {},
		          {},
		          0,
		          {} });
	}

	Times oursT, fitT, projectOutFitT, aamT, dlibT, detT;
	Errors oursE, aamE, dlibE, oursMappedE, aamMappedE, dlibUnshiftedE;
	std::array<Errors, kMapped.size()> dlibPointE;
	ShapeVector oursPrev, aamPrev, dlibPrev;
	int64_t frames = 0, reinitialised = 0, aamFailures = 0, dlibDetectorStarts = 0;
	std::vector<cv::Rect> aamRoi(1);
	std::vector<cv::Mat> aamOut;
	std::vector<cv::face::FacemarkAAM::Config> aamConfig(1);
	while (frames < args.frames) {
		Result<bool> got = (*src)->read(frame);
		if (!got)
			return fail(got.error().message());
		if (!*got)
			break;
		const cv::Mat &image = frame.image;
		const bool timed = frames >= args.warmup;

		// (a) ours and the other algorithms: the whole tracker step, each
		// first on every (variants + 1)-th frame. The step that runs first after
		// the baselines finds the caches cold (FacemarkAAM's fit sweeps them),
		// which cost it about 0.4 ms a frame (2026-12-25); rotating spreads that
		// evenly. Then our fit alone, and project-out's, from the same start.
		const TrackResult *ours = nullptr;
		const size_t steps = variants.size() + 1;
		for (size_t k = 0; k < steps; ++k) {
			const size_t i = (static_cast<size_t>(frames) + k) % steps;
			if (i == 0) {
				oursT.start();
				ours = &tracker.track(image);
				oursT.stop(timed);
				continue;
			}
			Variant &v = variants[i - 1];
			v.t.start();
			const TrackResult &vr = v.tracker->track(image);
			v.t.stop(timed);
			v.reinitialised += vr.reinitialised;
			v.shape = vr.shape;
		}
		const TrackResult &r = *ours;
		reinitialised += r.reinitialised;
		if (oursPrev.size() > 0) {
			fitter.setImage(image); // the grey pyramid: not part of the fit
			fitT.start();
			fitter.fit(oursPrev, fitOptions, fitResult);
			fitT.stop(timed);
			projectOutFitter.setImage(image);
			projectOutFitT.start();
			projectOutFitter.fit(oursPrev, fitOptions, projectOutResult);
			projectOutFitT.stop(timed);
		}
		oursPrev = r.shape;

		// (b) FacemarkAAM from the previous result's box; the first frame from
		// the box of its annotation (FacemarkAAM has no detector relation).
		FaceBox box;
		if (aamPrev.size() > 0 && plausibleBox(boxAroundShape(aamPrev), image.size()))
			box = boxAroundShape(aamPrev);
		else if (truth.count(frame.index))
			box = boxAroundShape(truth.at(frame.index));
		else
			box = { image.cols / 4.0, image.rows / 4.0, image.cols / 2.0,
				image.rows / 2.0, 0 };
		aamRoi[0] = cv::Rect(static_cast<int>(box.x), static_cast<int>(box.y),
		                     static_cast<int>(box.width), static_cast<int>(box.height));
		aamConfig[0] = aamStart.config(box);
		try {
			aamT.start();
			aam->fitConfig(image, aamRoi, aamOut, aamConfig);
			aamT.stop(timed);
			aamPrev = toShape(aamOut.at(0));
			if (!aamPrev.allFinite()) {
				++aamFailures;
				aamPrev.resize(0);
			}
		} catch (const cv::Exception &) {
			++aamFailures;
			aamPrev.resize(0);
		}

		// (c) dlib's shape predictor from the previous result's box; the first
		// frame from its detector's box. Then the detector alone.
		if (dlibPrev.size() > 0) {
			box = boxAroundShape(dlibPrev);
		} else {
			const std::vector<FaceBox> found = detector->detect(image);
			box = found.empty() ? boxAroundShape(truth.count(frame.index)
			                                             ? truth.at(frame.index)
			                                             : r.shape)
			                    : found.front();
			++dlibDetectorStarts;
		}
		dlibT.start();
		dlibPrev = predictor->predict(image, box);
		dlibT.stop(timed);
		detT.start();
		detector->detect(image);
		detT.stop(timed);

		auto it = truth.find(frame.index);
		if (it != truth.end() && !training.count(frame.index)) {
			const ShapeVector &g = it->second;
			oursE.add(meanError(r.shape, g));
			oursMappedE.add(mappedError(r.shape, g));
			for (Variant &v : variants)
				v.e.add(meanError(v.shape, g));
			if (aamPrev.size() == 2 * kPoints) {
				aamE.add(meanError(aamPrev, g));
				aamMappedE.add(mappedError(aamPrev, g));
			}
			dlibE.add(dlibError(dlibPrev, g, dlibShift));
			dlibUnshiftedE.add(dlibError(dlibPrev, g, { 0, 0 }));
			for (size_t k = 0; k < kMapped.size(); ++k)
				dlibPointE[k].add(cv::norm(mappedIbug(dlibPrev, kMapped[k]) +
				                           dlibShift - point(g, kMapped[k].fgnet)) /
				                  iod(g));
		}
		++frames;
	}
	if (oursT.ms.empty())
		return fail(video.string() + ": fewer frames than --warmup, none was timed");

	nlohmann::json j;
	j["video"] = video.string();
	j["frames"] = frames;
	j["warmup_frames"] = std::min<int64_t>(args.warmup, frames);
	j["timed_frames"] = oursT.ms.size();
	j["evaluated_frames"] = oursE.e.size();
	j["training_frames"] = std::vector<int64_t>(training.begin(), training.end());
	j["threads"] = 1;
	j["hardware_threads"] = std::thread::hardware_concurrency();
	j["build_type"] = TH_BUILD_TYPE;

	j["ours_ms_per_frame"] = oursT.mean();
	j["ours_ms_per_frame_median"] = oursT.median();
	j["ours_fps"] = 1000 / oursT.mean();
	j["ours_fit_ms_per_frame"] = fitT.mean();
	j["ours_fit_ms_per_frame_median"] = fitT.median();
	j["project_out_fit_ms_per_frame"] = projectOutFitT.mean();
	j["ours_fit_over_project_out_fit"] = fitT.mean() / projectOutFitT.mean();
	j["ours_reinitialised"] = reinitialised;
	j["facemark_aam_ms_per_frame"] = aamT.mean();
	j["facemark_aam_ms_per_frame_median"] = aamT.median();
	j["facemark_aam_failures"] = aamFailures;
	j["dlib_ms_per_frame"] = dlibT.mean();
	j["dlib_ms_per_frame_median"] = dlibT.median();
	j["dlib_detector_starts"] = dlibDetectorStarts;
	j["dlib_detector_ms_per_frame"] = detT.mean();
	j["dlib_detector_ms_per_frame_median"] = detT.median();
	j["facemark_over_ours"] = aamT.mean() / oursT.mean();
	j["facemark_over_ours_median"] = aamT.median() / oursT.median();
	j["dlib_over_ours"] = dlibT.mean() / oursT.mean();
	j["dlib_over_ours_median"] = dlibT.median() / oursT.median();

	j["ours_error_iod"] = oursE.mean();
	j["ours_error_iod_median"] = oursE.median();
	j["facemark_aam_error_iod"] = aamE.mean();
	j["facemark_aam_error_iod_median"] = aamE.median();
	j["facemark_aam_evaluated_frames"] = aamE.e.size();
	// On the points dlib's markup shares with FGNET's (kMapped), so that the three
	// can be compared; dlib after removing one global shift (dlib_shift_px).
	std::vector<std::string> mappedNames;
	nlohmann::json perPoint = nlohmann::json::object();
	for (size_t k = 0; k < kMapped.size(); ++k) {
		mappedNames.push_back(std::string(kMapped[k].name) + " (fgnet " +
		                      std::to_string(kMapped[k].fgnet) + ")");
		perPoint[kMapped[k].name] = dlibPointE[k].mean();
	}
	j["mapped_points"] = mappedNames;
	j["ours_error_iod_mapped"] = oursMappedE.mean();
	j["facemark_aam_error_iod_mapped"] = aamMappedE.mean();
	j["dlib_error_iod"] = dlibE.mean();
	j["dlib_error_iod_median"] = dlibE.median();
	j["dlib_error_iod_unshifted"] = dlibUnshiftedE.mean();
	j["dlib_point_error_iod"] = perPoint;
	j["dlib_shift_px"] = { dlibShift.x, dlibShift.y };
	j["dlib_shift_samples"] = shiftSamples;

	// CPU time of the thread per frame (see threadCpuMs).
	for (const auto &[name, t] : { std::pair<const char *, const Times *>{ "ours", &oursT },
	                               { "ours_fit", &fitT },
	                               { "project_out_fit", &projectOutFitT },
	                               { "facemark_aam", &aamT },
	                               { "dlib", &dlibT },
	                               { "dlib_detector", &detT } }) {
		j[std::string(name) + "_cpu_ms_per_frame"] = t->cpuMean();
		j[std::string(name) + "_cpu_ms_per_frame_median"] = t->cpuMedian();
	}
	j["facemark_over_ours_cpu"] = aamT.cpuMean() / oursT.cpuMean();

	// Every fitting algorithm beside the baselines: the whole tracker step per
	// frame (wall and thread CPU), its error and restarts.
	nlohmann::json algorithms = nlohmann::json::object();
	algorithms["map-project-out"] = { { "ms_per_frame", oursT.mean() },
		                          { "cpu_ms_per_frame", oursT.cpuMean() },
		                          { "error_iod", oursE.mean() },
		                          { "error_iod_median", oursE.median() },
		                          { "reinitialised", reinitialised },
		                          { "facemark_over_it", aamT.mean() / oursT.mean() },
		                          { "dlib_over_it", dlibT.mean() / oursT.mean() } };
	for (const Variant &v : variants)
		algorithms[v.name] = { { "ms_per_frame", v.t.mean() },
			               { "cpu_ms_per_frame", v.t.cpuMean() },
			               { "error_iod", v.e.mean() },
			               { "error_iod_median", v.e.median() },
			               { "reinitialised", v.reinitialised },
			               { "facemark_over_it", aamT.mean() / v.t.mean() },
			               { "dlib_over_it", dlibT.mean() / v.t.mean() } };
	j["algorithms"] = algorithms;
	j["dlib_over_ours_cpu"] = dlibT.cpuMean() / oursT.cpuMean();

	// What each fits with: our finest level's pixels and parameters; FacemarkAAM's
	// fixed iteration count and its upper limits on shape and texture components
	// (it keeps fewer when the training set has fewer frames).
	j["ours_shape_params"] = model->shape().numParams();
	j["ours_prior_shape_params"] = model->priorShape().numParams();
	j["ours_fit_levels"] = model->fitLevels().size();
	j["ours_fit_pixels"] = model->fitLevels().front().warp.numPixels();
	j["facemark_aam_iterations"] = aamParams.n_iter;
	j["facemark_aam_max_shape_params"] = aamParams.n;
	j["facemark_aam_max_texture_params"] = aamParams.m;
	j["ours_train_s"] = trainOursS;
	j["facemark_aam_train_s"] = trainAamS;

	const std::string text = j.dump(2) + "\n";
	std::fputs(text.c_str(), stdout);
	if (!args.json.empty()) {
		Status s = writeFileAtomic(args.json, text);
		if (!s)
			return fail(s.error().message());
	}
	return kExitOk;
}

} // namespace
} // namespace th

int main(int argc, char **argv)
{
	th::Args args;
	CLI::App app{
		"Tracking speed and accuracy: ours against FacemarkAAM and dlib, on the FGNET "
		"talking-face video (one thread)"
	};
	app.add_option("--data", args.data,
	               "Shared data folder holding franck/ (default: $TH_DATA_DIR, else the source "
	               "tree's ../shared/data)");
	app.add_option("--frames", args.frames, "Frames to track from frame 0")
	        ->capture_default_str()
	        ->check(CLI::Range(2, 100000));
	app.add_option("--warmup", args.warmup, "Leading frames tracked but not timed")
	        ->capture_default_str()
	        ->check(CLI::Range(0, 1000));
	app.add_option("--train-count", args.trainCount, "Training frames")
	        ->capture_default_str()
	        ->check(CLI::Range(3, 1000));
	app.add_option("--json", args.json, "Also write the JSON here");
	CLI11_PARSE(app, argc, argv);
	return th::run(args);
}
