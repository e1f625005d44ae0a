#include "tracking/training_set.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "capture/image_file.h"
#include "capture/source_factory.h"
#include "platform/landmarks_csv.h"
#include "platform/log.h"
#include "platform/pts.h"
#include "tracking/face_detector.h"
#include "tracking/frame_selection.h"
#include "tracking/landmark_predictor.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Training)

Result<TrainingSet> loadImageFolder(const fs::path &images, const fs::path &landmarks, double scale)
{
	std::error_code ec;
	if (!fs::is_directory(images, ec))
		return Error{ ErrorCode::NotFound, images.string() + ": not a folder" };
	if (!fs::is_directory(landmarks, ec))
		return Error{ ErrorCode::NotFound, landmarks.string() + ": not a folder" };
	std::vector<fs::path> files;
	for (const fs::directory_entry &e : fs::directory_iterator(images, ec)) {
		std::string ext = e.path().extension().string();
		std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
		if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm" ||
		    ext == ".pgm" || ext == ".bmp")
			files.push_back(e.path());
	}
	std::sort(files.begin(), files.end());
	TrainingSet set;
	fs::path firstPts;
	for (const fs::path &f : files) {
		const fs::path pts = landmarks / (f.stem().string() + ".pts");
		if (!fs::exists(pts, ec))
			continue;
		Result<std::vector<double>> xy = readPts(pts);
		if (!xy)
			return xy.error();
		if (!set.shapes.empty() &&
		    static_cast<Eigen::Index>(xy->size()) != set.shapes.front().size())
			return Error{ ErrorCode::InvalidArgument,
				      pts.string() + ": has " + std::to_string(xy->size() / 2) +
				              " points, but " + firstPts.string() + " has " +
				              std::to_string(set.shapes.front().size() / 2) };
		Result<cv::Mat> img = readImageFile(f);
		if (!img)
			return img.error();
		if (set.shapes.empty())
			firstPts = pts;
		set.shapes.push_back(Eigen::Map<Eigen::VectorXd>(
		                             xy->data(), static_cast<Eigen::Index>(xy->size())) *
		                     scale);
		set.images.push_back(std::move(*img));
		set.names.push_back(f.stem().string());
	}
	if (set.images.empty())
		return Error{ ErrorCode::NotFound, "no image in " + images.string() +
			                                   " has a .pts file of the same name in " +
			                                   landmarks.string() };
	return set;
}

Status addLabellingFolder(TrainingSet &set, const fs::path &dir, double scale)
{
	Result<TrainingSet> more = loadImageFolder(dir, dir, scale);
	if (!more)
		return more.error();
	if (!set.shapes.empty() && more->shapes.front().size() != set.shapes.front().size())
		return Error{ ErrorCode::InvalidArgument,
			      dir.string() + ": labels of " +
			              std::to_string(more->shapes.front().size() / 2) +
			              " points, the training set's have " +
			              std::to_string(set.shapes.front().size() / 2) };
	for (size_t i = 0; i < more->images.size(); ++i) {
		set.images.push_back(std::move(more->images[i]));
		set.shapes.push_back(std::move(more->shapes[i]));
		set.names.push_back((dir / more->names[i]).string());
	}
	return {};
}

Result<TrainingSet> loadCorpusFrames(const fs::path &corpusDir,
                                     const std::vector<TakeFrame> &frames)
{
	Result<Corpus> corpus = Corpus::open(corpusDir);
	if (!corpus)
		return corpus.error();
	std::map<std::string, std::vector<int64_t>> byTake;
	for (const TakeFrame &f : frames)
		byTake[f.first].push_back(f.second);
	TrainingSet set;
	for (auto &[take, indices] : byTake) {
		std::sort(indices.begin(), indices.end());
		const fs::path dir = corpus->takeDir(take);
		Result<LandmarkTable> marks = readLandmarksCsv(dir / corpus_file::kLandmarks);
		if (!marks)
			return marks.error();
		Result<std::unique_ptr<FrameSource>> src =
		        openFrameSource(takeUri(corpusDir, take));
		if (!src)
			return src.error();
		Frame frame;
		size_t next = 0;
		while (next < indices.size()) {
			Result<bool> got = (*src)->read(frame);
			if (!got)
				return got.error();
			if (!*got)
				return Error{ ErrorCode::InvalidArgument,
					      take + ": has no frame " +
					              std::to_string(indices[next]) };
			if (frame.index != indices[next])
				continue;
			if (static_cast<size_t>(frame.index) >= marks->rows())
				return Error{ ErrorCode::InvalidArgument,
					      (dir / corpus_file::kLandmarks).string() +
					              ": no row for frame " +
					              std::to_string(frame.index) };
			const double *row = marks->row(static_cast<size_t>(frame.index));
			set.images.push_back(frame.image.clone());
			set.shapes.push_back(
			        Eigen::Map<const Eigen::VectorXd>(row, 2 * marks->numPoints));
			set.names.push_back(take + ":" + std::to_string(frame.index));
			++next;
		}
	}
	return set;
}

Result<std::vector<TakeFrame>> pickCorpusFrames(const fs::path &corpusDir,
                                                const std::vector<std::string> &takes, int count)
{
	Result<Corpus> corpus = Corpus::open(corpusDir);
	if (!corpus)
		return corpus.error();
	std::vector<TakeFrame> all;
	std::vector<ShapeVector> shapes;
	for (const std::string &take : takes) {
		Result<LandmarkTable> marks =
		        readLandmarksCsv(corpus->takeDir(take) / corpus_file::kLandmarks);
		if (!marks)
			return marks.error();
		for (size_t r = 0; r < marks->rows(); ++r) {
			all.emplace_back(take, marks->frame[r]);
			shapes.push_back(Eigen::Map<const Eigen::VectorXd>(marks->row(r),
			                                                   2 * marks->numPoints));
		}
	}
	if (shapes.empty())
		return Error{ ErrorCode::InvalidArgument, "the takes have no landmarks" };
	// Pose-normalise (align to the first shape) so that the selection covers
	// articulation, not head motion.
	Eigen::MatrixXf features(static_cast<Eigen::Index>(shapes.size()), shapes.front().size());
	for (size_t i = 0; i < shapes.size(); ++i) {
		const ShapeVector a = alignSimilarity(shapes[i], shapes.front()).apply(shapes[i]);
		features.row(static_cast<Eigen::Index>(i)) = a.cast<float>().transpose();
	}
	std::vector<TakeFrame> picked;
	for (int i : selectCoveringFrames(features, count))
		picked.push_back(all[static_cast<size_t>(i)]);
	return picked;
}

Result<std::vector<TakeFrame>> parseFrameList(const std::string &spec)
{
	std::string text = spec;
	std::error_code ec;
	if (fs::is_regular_file(spec, ec)) {
		Result<std::string> f = readFile(spec, 16 << 20);
		if (!f)
			return f.error();
		text = *f;
	}
	for (char &c : text)
		if (c == ',' || c == '\n' || c == '\r' || c == '\t')
			c = ' ';
	std::istringstream in(text);
	std::vector<TakeFrame> frames;
	std::string item;
	while (in >> item) {
		const size_t colon = item.find(':');
		std::string take, index;
		if (colon != std::string::npos) {
			take = item.substr(0, colon);
			index = item.substr(colon + 1);
		} else {
			take = item;
			if (!(in >> index))
				return Error{ ErrorCode::InvalidArgument,
					      "frame list: " + item + " has no frame" };
		}
		char *end = nullptr;
		const long long n = std::strtoll(index.c_str(), &end, 10);
		if (take.empty() || end == index.c_str() || *end != '\0' || n < 0)
			return Error{ ErrorCode::InvalidArgument,
				      "frame list: bad entry \"" + item + "\"" };
		frames.emplace_back(take, n);
	}
	if (frames.empty())
		return Error{ ErrorCode::InvalidArgument, "the frame list is empty" };
	return frames;
}

Result<FaceModel> trainFaceModel(const TrainingSet &set, const FaceModelOptions &options,
                                 bool learnDetectorPrior, bool mapPredictor)
{
	Result<FaceModel> model = FaceModel::train(set.images, set.shapes, options);
	if (!model)
		return model.error();
	if (!learnDetectorPrior)
		return model;
	std::unique_ptr<DlibFaceDetector> detector = DlibFaceDetector::create(1);
	if (Result<BoxPrior> prior = learnBoxPrior(*detector, *model, set.images, set.shapes))
		model->setBoxPrior(*prior);
	else
		TH_LOG(Training, Warning) << prior.error().message()
		                          << ": the tracker will initialise from the training "
		                             "frames' mean pose";
	if (mapPredictor) {
		// dlib's generic predictor restarts the tracker after a lost fit, once
		// its points are mapped to this model's markup.
		Result<std::shared_ptr<const LandmarkPredictor>> predictor =
		        LandmarkPredictor::shared();
		Result<MarkupMapping> mapping =
		        predictor ? learnPredictorMapping(*detector, **predictor, set.images,
		                                          set.shapes)
		                  : Result<MarkupMapping>(predictor.error());
		if (mapping)
			model->setPredictorMapping(std::move(*mapping));
		else
			TH_LOG(Training, Warning) << mapping.error().message()
			                          << ": the tracker will not restart from the "
			                             "landmark predictor";
	}
	return model;
}

} // namespace th
