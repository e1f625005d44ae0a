#include "synth/take_curve.h"

#include <vector>

#include "capture/corpus_layout.h"
#include "platform/frames_csv.h"
#include "tracking/face_trajectory.h"

namespace th {

Result<TakeCurve> loadTakeCurve(const Corpus &corpus, const FaceModel &model, const std::string &id,
                                const std::string &paramsName, double minConfidence)
{
	const fs::path dir = corpus.takeDir(id);
	const fs::path paramsPath = dir / paramsName;
	Result<FaceTrajectory> traj = readFaceTrajectory(paramsPath);
	if (!traj)
		return traj.error();
	if (Status s = checkTrajectoryModel(*traj, model, paramsPath); !s)
		return s.error();
	if (traj->frames() == 0)
		return Error{ ErrorCode::Corrupt, paramsPath.string() + ": no frames" };
	Result<TakeInfo> info = corpus.readTake(id);
	if (!info)
		return info.error();
	const fs::path framesPath = dir / corpus_file::kFrames;
	Result<std::vector<int64_t>> stamps = readFramesCsv(framesPath);
	if (!stamps)
		return stamps.error();

	TakeCurve out;
	std::vector<double> times;
	std::vector<Eigen::Index> rows;
	times.reserve(traj->frames());
	rows.reserve(traj->frames());
	for (size_t r = 0; r < traj->frames(); ++r) {
		const int64_t f = traj->frame[r];
		if (f < 0 || static_cast<size_t>(f) >= stamps->size())
			return Error{ ErrorCode::Corrupt,
				      paramsPath.string() + ": frame " + std::to_string(f) +
				              " is not in " + framesPath.string() };
		if (static_cast<double>(traj->confidence[r]) < minConfidence) {
			++out.dropped;
			continue;
		}
		const double t = static_cast<double>((*stamps)[static_cast<size_t>(f)] -
		                                     info->audioStartNs) *
		                 1e-9;
		if (!times.empty() && !(t > times.back())) {
			++out.dropped;
			continue;
		}
		times.push_back(t);
		rows.push_back(static_cast<Eigen::Index>(r));
	}
	// No frame confident enough: an empty curve, which the caller skips or refuses.
	if (times.empty())
		return out;
	const Eigen::Index dims = traj->bs.cols() + traj->ba.cols();
	out.values.resize(static_cast<Eigen::Index>(rows.size()), dims);
	out.pose.resize(static_cast<Eigen::Index>(rows.size()), traj->pose.cols());
	for (size_t i = 0; i < rows.size(); ++i) {
		const auto row = static_cast<Eigen::Index>(i);
		out.values.row(row) << traj->bs.row(rows[i]), traj->ba.row(rows[i]);
		out.pose.row(row) = traj->pose.row(rows[i]);
	}
	out.start = times.front();
	out.end = times.back();
	Result<HermiteTrajectory> curve = HermiteTrajectory::fit(std::move(times), out.values);
	if (!curve)
		return curve.error().withContext(paramsPath.string());
	out.curve = std::move(*curve);
	return out;
}

} // namespace th
