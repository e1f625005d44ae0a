#include "tracking/parameter_track.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "tracking/face_trajectory.h"

namespace th {

namespace {

std::vector<std::string> split(const std::string &line)
{
	std::vector<std::string> out;
	std::string cell;
	std::istringstream in(line);
	while (std::getline(in, cell, ','))
		out.push_back(cell);
	return out;
}

Result<ParameterTrack> readCsv(const fs::path &path, const FaceModel &model)
{
	Result<std::string> text = readFile(path, uint64_t{ 1 } << 30);
	if (!text)
		return text.error();
	auto bad = [&](size_t line, const std::string &what) {
		return Error{ ErrorCode::InvalidArgument,
			      path.string() + ":" + std::to_string(line) + ": " + what };
	};
	const int ts = model.shape().numParams(), ta = model.appearance().numParams();
	std::istringstream in(*text);
	std::string line;
	if (!std::getline(in, line))
		return bad(1, "empty file: expected the header frame,time,bs0,..,ba0,..");
	if (!line.empty() && line.back() == '\r')
		line.pop_back();
	const std::vector<std::string> header = split(line);
	const size_t columns = 2 + static_cast<size_t>(ts + ta);
	bool ok = header.size() == columns && header[0] == "frame" && header[1] == "time";
	for (int k = 0; ok && k < ts; ++k)
		ok = header[2 + static_cast<size_t>(k)] == "bs" + std::to_string(k);
	for (int k = 0; ok && k < ta; ++k)
		ok = header[2 + static_cast<size_t>(ts + k)] == "ba" + std::to_string(k);
	if (!ok)
		return bad(1, "the header is not frame,time,bs0..bs" + std::to_string(ts - 1) +
		                      ",ba0..ba" + std::to_string(ta - 1) + " (the model has " +
		                      std::to_string(ts) + " shape and " + std::to_string(ta) +
		                      " appearance parameters)");
	std::vector<double> values;
	ParameterTrack t;
	size_t lineNo = 1;
	while (std::getline(in, line)) {
		++lineNo;
		if (!line.empty() && line.back() == '\r')
			line.pop_back();
		if (line.empty())
			continue;
		const std::vector<std::string> cells = split(line);
		if (cells.size() != columns)
			return bad(lineNo, std::to_string(cells.size()) + " columns, expected " +
			                           std::to_string(columns));
		for (size_t c = 1; c < cells.size(); ++c) {
			char *end = nullptr;
			errno = 0;
			const double v = std::strtod(cells[c].c_str(), &end);
			if (end == cells[c].c_str() || *end != '\0' || errno == ERANGE ||
			    !std::isfinite(v))
				return bad(lineNo, "not a number: \"" + cells[c] + "\"");
			if (c == 1)
				t.times.push_back(v);
			else
				values.push_back(v);
		}
		if (t.times.size() > 1 && !(t.times.back() > t.times[t.times.size() - 2]))
			return bad(lineNo, "time does not increase");
	}
	if (t.times.empty())
		return bad(lineNo, "no frames");
	const auto n = static_cast<Eigen::Index>(t.times.size());
	const auto all = Eigen::Map<
	        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
	        values.data(), n, ts + ta);
	t.bs = all.leftCols(ts);
	t.ba = all.rightCols(ta);
	t.fps = t.times.size() > 1 ? static_cast<double>(t.times.size() - 1) /
	                                     (t.times.back() - t.times.front())
	                           : 25.0;
	return t;
}

} // namespace

Result<ParameterTrack> readParameterTrack(const fs::path &path, const FaceModel &model)
{
	if (path.extension() == ".csv")
		return readCsv(path, model);
	Result<FaceTrajectory> traj = readFaceTrajectory(path);
	if (!traj)
		return traj.error();
	if (Status s = checkTrajectoryModel(*traj, model, path); !s)
		return s.error();
	if (traj->frames() == 0)
		return Error{ ErrorCode::InvalidArgument, path.string() + ": no frames" };
	if (!(traj->fps > 0))
		return Error{ ErrorCode::InvalidArgument, path.string() + ": no frame rate" };
	ParameterTrack t;
	t.fps = traj->fps;
	t.bs = traj->bs;
	t.ba = traj->ba;
	for (size_t r = 0; r < traj->frames(); ++r) {
		t.times.push_back(static_cast<double>(traj->frame[r]) / traj->fps);
		t.pose.push_back(traj->encoding(r).pose);
	}
	return t;
}

std::string parameterCsv(const std::vector<double> &times, const Eigen::MatrixXd &params,
                         int shapeParams)
{
	std::string out = "frame,time";
	for (int k = 0; k < shapeParams; ++k)
		out += ",bs" + std::to_string(k);
	for (Eigen::Index k = shapeParams; k < params.cols(); ++k)
		out += ",ba" + std::to_string(k - shapeParams);
	out += "\n";
	char buf[64];
	for (size_t f = 0; f < times.size(); ++f) {
		std::snprintf(buf, sizeof(buf), "%zu,%.6f", f, times[f]);
		out += buf;
		for (Eigen::Index d = 0; d < params.cols(); ++d) {
			std::snprintf(buf, sizeof(buf), ",%.6f",
			              params(static_cast<Eigen::Index>(f), d));
			out += buf;
		}
		out += "\n";
	}
	return out;
}

} // namespace th
