#include "capture/take_rules.h"

#include <cmath>
#include <string>

namespace th {

namespace {

Error invalid(const std::string &message)
{
	return Error{ ErrorCode::InvalidArgument, message };
}

} // namespace

Status checkTakeLandmarks(const LandmarkTable &table, int64_t frames)
{
	if (static_cast<int64_t>(table.rows()) != frames)
		return invalid(std::to_string(table.rows()) + " rows for " +
		               std::to_string(frames) + " frames");
	for (size_t r = 0; r < table.rows(); r++)
		if (table.frame[r] != static_cast<int64_t>(r))
			return invalid("row " + std::to_string(r + 1) + " is for frame " +
			               std::to_string(table.frame[r]) + ", not " +
			               std::to_string(r) + ": rows are frames 0.." +
			               std::to_string(frames - 1));
	if (table.xy.size() != table.rows() * 2 * static_cast<size_t>(table.numPoints) ||
	    (!table.confidence.empty() && table.confidence.size() != table.rows()))
		return invalid("the table's sizes do not agree");
	for (double v : table.xy)
		if (!std::isfinite(v))
			return invalid("landmarks must be finite");
	return {};
}

Status checkTakePhones(const std::vector<Label> &labels, int64_t endHtk, const char *media)
{
	if (labels.empty())
		return invalid("no labels");
	for (size_t i = 0; i < labels.size(); i++) {
		const Label &l = labels[i];
		if (l.name.empty() || l.name.find_first_of(" \t\r\n") != std::string::npos)
			return invalid("label " + std::to_string(i + 1) + ": \"" + l.name +
			               "\" is not one word");
		if (l.end <= l.start)
			return invalid("label " + std::to_string(i + 1) + " (\"" + l.name +
			               "\") ends where it starts or before");
		if (i > 0 && l.start != labels[i - 1].end)
			return invalid("gap before label " + std::to_string(i + 1) + " (\"" +
			               l.name + "\" at " + std::to_string(l.start) + ")");
	}
	if (labels.back().end > endHtk)
		return invalid("last label ends at " + std::to_string(labels.back().endSeconds()) +
		               " s, after the end of the " + media + " at " +
		               std::to_string(static_cast<double>(endHtk) * 1e-7) + " s");
	return {};
}

Status checkTakeAudioLength(int64_t audioFrames, int audioRate, int64_t frames, double fps)
{
	const double audioSeconds = static_cast<double>(audioFrames) / audioRate;
	const double videoSeconds = static_cast<double>(frames) / fps;
	if (std::abs(audioSeconds - videoSeconds) > 1.0 / fps + 1e-9)
		return invalid("lasts " + std::to_string(audioSeconds) + " s, the video " +
		               std::to_string(videoSeconds) + " s: more than one frame apart");
	return {};
}

} // namespace th
