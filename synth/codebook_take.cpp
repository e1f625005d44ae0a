#include "synth/codebook_take.h"

#include <cmath>
#include <cstdio>

#include "platform/htk_label.h"
#include "platform/log.h"
#include "synth/take_curve.h"
#include "tracking/face_trajectory.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(CodebookTake)

namespace {

std::string seconds(double s)
{
	char buf[32];
	std::snprintf(buf, sizeof(buf), "%.3f s", s);
	return buf;
}

} // namespace

Result<LoadedTake> loadCodebookTake(const Corpus &corpus, const FaceModel &model,
                                    const std::string &id, const CodebookOptions &options)
{
	LoadedTake out;
	const fs::path dir = corpus.takeDir(id);
	const fs::path paramsPath = dir / options.paramsName;
	const fs::path labelsPath = dir / options.labelsName;
	std::error_code ec;
	if (!fs::exists(paramsPath, ec)) {
		out.skip = LoadedTake::Skip::NoParams;
		out.warning =
		        "take " + id + ": no " + options.paramsName + " (not tracked?), skipped";
		return out;
	}
	if (!fs::exists(labelsPath, ec)) {
		out.skip = LoadedTake::Skip::NoLabels;
		out.warning =
		        "take " + id + ": no " + options.labelsName + " (not aligned?), skipped";
		return out;
	}

	Result<TakeCurve> loaded =
	        loadTakeCurve(corpus, model, id, options.paramsName, options.minConfidence);
	if (!loaded)
		return loaded.error();
	if (loaded->values.rows() == 0) {
		out.skip = LoadedTake::Skip::Lost;
		out.warning = "take " + id + ": no frame of " + options.paramsName +
		              " has a tracking confidence of " +
		              std::to_string(options.minConfidence) +
		              " or more (the tracker lost the face throughout), skipped";
		return out;
	}
	out.dropped = loaded->dropped;
	out.sum = loaded->values.colwise().sum().transpose();
	out.sumSq = loaded->values.cwiseAbs2().colwise().sum().transpose();
	out.poseSum = loaded->pose.colwise().sum().transpose();
	out.frames = loaded->values.rows();
	const Eigen::Index dims = loaded->values.cols();
	const double tStart = loaded->start;
	const double tEnd = loaded->end;
	HermiteTrajectory *curve = &loaded->curve;

	Result<std::vector<Label>> labels = readHtkLabels(labelsPath);
	if (!labels)
		return labels.error();
	if (labels->empty())
		return Error{ ErrorCode::InvalidArgument, labelsPath.string() + ": no labels" };
	// The last frame is shown for one frame period, so a label may end up to one
	// frame after its timestamp (plus HTK's 100 ns rounding); the curve holds its
	// last value there. Anything later means labels and video do not belong together.
	const double frame = 1 / corpus.info().fps;
	const double slack = frame + 2e-7;
	for (size_t i = 0; i < labels->size(); ++i) {
		const Label &l = (*labels)[i];
		Result<Phone> phone = phoneFromName(l.name);
		if (!phone)
			return Error{ ErrorCode::InvalidArgument,
				      labelsPath.string() + ": label " + std::to_string(i + 1) +
				              " '" + l.name + "' is not a phone of the phone set" };
		const double start = l.startSeconds();
		const double end = l.endSeconds();
		if (end > tEnd + slack)
			return Error{ ErrorCode::InvalidArgument,
				      labelsPath.string() + ": label " + std::to_string(i + 1) +
				              " '" + l.name + "' ends at " + seconds(end) + ", " +
				              seconds(end - tEnd) + " after the last frame of " +
				              paramsPath.string() + " (" + seconds(tEnd) +
				              "), more than one frame" };
		if (start < tStart - slack && end <= tStart)
			TH_LOG(CodebookTake, Debug) << labelsPath.string() << ": label " << i + 1
			                            << " lies before the first frame";
		out.clamped += end > tEnd;
		PhoneSegment seg;
		seg.index = static_cast<int32_t>(i);
		seg.phone = *phone;
		seg.start = start;
		seg.end = end;
		out.segments.push_back(seg);
	}

	// Section 4.2: every observation sampled at five equidistant points over its
	// duration, kept so the matrix can be recomputed without rereading the take.
	constexpr int L = kSimilaritySamples;
	out.samples.resize(static_cast<Eigen::Index>(out.segments.size()), dims * L);
	HermiteTrajectory::Matrix five(L, dims);
	for (size_t s = 0; s < out.segments.size(); ++s) {
		const PhoneSegment &seg = out.segments[s];
		curve->sample(seg.start, seg.end, L,
		              std::span<double>(five.data(), static_cast<size_t>(five.size())));
		for (Eigen::Index k = 0; k < dims; ++k)
			for (Eigen::Index l = 0; l < L; ++l)
				out.samples(static_cast<Eigen::Index>(s), k * L + l) = five(l, k);
	}

	out.take.id = id;
	out.take.trajectory = std::move(loaded->curve);
	out.take.segmentCount = static_cast<int32_t>(out.segments.size());
	out.take.frames = out.frames;
	return out;
}

} // namespace th
