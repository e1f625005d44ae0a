#include "tracking/labelling_folder.h"

#include <cstdio>

#include "capture/image_file.h"
#include "platform/log.h"
#include "platform/pts.h"
#include "tracking/contact_sheet.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(LabellingFolder)

namespace {

constexpr std::string_view kStemPrefix = "frame_";
constexpr const char *kSheetName = "contact_sheet.png";

// The frame number of "frame_NNNNNN.png" / ".pts" (at least six digits), or -1.
int64_t frameOfName(const std::string &name, std::string &ext)
{
	if (!name.starts_with(kStemPrefix) || name.size() < kStemPrefix.size() + 6 + 4)
		return -1;
	ext = name.substr(name.size() - 4);
	if (ext != ".png" && ext != ".pts")
		return -1;
	const std::string digits =
	        name.substr(kStemPrefix.size(), name.size() - 4 - kStemPrefix.size());
	if (digits.size() > 12)
		return -1;
	int64_t index = 0;
	for (char c : digits) {
		if (c < '0' || c > '9')
			return -1;
		index = index * 10 + (c - '0');
	}
	return labelFrameStem(index) == name.substr(0, name.size() - 4) ? index : -1;
}

bool samePixels(const cv::Mat &a, const cv::Mat &b)
{
	return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

} // namespace

std::string labelFrameStem(int64_t index)
{
	char s[32];
	std::snprintf(s, sizeof(s), "frame_%06lld", static_cast<long long>(index));
	return s;
}

Result<std::unique_ptr<LabellingFolder>> LabellingFolder::open(const fs::path &dir)
{
	if (Status s = createDirectories(dir); !s)
		return s.error();
	std::unique_ptr<LabellingFolder> folder(new LabellingFolder(dir));
	std::error_code ec;
	for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
		std::string ext;
		const int64_t index = frameOfName(it->path().filename().string(), ext);
		if (index < 0)
			continue;
		std::error_code typeEc;
		if (!it->is_regular_file(typeEc) || it->is_symlink(typeEc))
			return Error{ ErrorCode::InvalidArgument,
				      it->path().string() + ": is not a regular file" };
		Earlier &e = folder->earlier_[index];
		(ext == ".png" ? e.png : e.pts) = true;
	}
	if (ec)
		return Error{ ErrorCode::Io, dir.string() + ": cannot list: " + ec.message() };
	return folder;
}

Result<std::vector<double>> LabellingFolder::addFrame(int64_t index, const cv::Mat &image,
                                                      bool chosen, bool proposed,
                                                      std::span<const double> proposal)
{
	const std::string stem = labelFrameStem(index);
	const fs::path png = dir_ / (stem + ".png"), pts = dir_ / (stem + ".pts");
	Earlier was;
	if (auto it = earlier_.find(index); it != earlier_.end()) {
		it->second.visited = true;
		was = it->second;
	}
	if (was.png) {
		cv::Mat earlierImage;
		if (Status s = readImageFile(png, earlierImage); !s)
			return Error{ s.error().code(),
				      s.error().message() + " (a frame of an earlier run)" };
		if (!samePixels(earlierImage, image))
			return Error{ ErrorCode::InvalidArgument,
				      png.string() + ": is not frame " + std::to_string(index) +
				              " of this video: the folder labels another video; "
				              "give another --out" };
	}
	// Whether the earlier .pts is the user's: anything but exactly the
	// proposal this run makes for the frame.
	std::vector<double> users;
	bool usersKept = false;
	if (was.pts) {
		Result<std::vector<double>> earlierPts = readPts(pts);
		const bool untouched = proposed && !proposal.empty() && earlierPts &&
		                       std::equal(earlierPts->begin(), earlierPts->end(),
		                                  proposal.begin(), proposal.end());
		if (!untouched) {
			usersKept = true;
			if (earlierPts)
				users = std::move(*earlierPts);
			kept_.push_back(pts.filename().string());
		}
	}

	if (!chosen) {
		// The frame is no longer asked for: its files go, unless they hold
		// someone's work.
		if (!usersKept) {
			if (was.png)
				toRemove_.push_back(png);
			if (was.pts)
				toRemove_.push_back(pts);
		}
		return users;
	}
	if (!was.png) {
		Result<fs::path> staged = outputs_.stageFile(png);
		if (!staged)
			return staged.error();
		if (Status s = writePng(*staged, image); !s)
			return outputs_.explain(s.error());
	}
	if (usersKept)
		return users;
	if (proposal.empty())
		return std::vector<double>{}; // no face found: the frame alone, to label by hand
	Result<fs::path> staged = outputs_.stageFile(pts);
	if (!staged)
		return staged.error();
	if (Status s = writePts(*staged, proposal); !s)
		return outputs_.explain(s.error());
	return std::vector<double>(proposal.begin(), proposal.end());
}

Status LabellingFolder::commit(const cv::Mat &contactSheet)
{
	Result<fs::path> sheet = outputs_.stageFile(dir_ / kSheetName);
	if (!sheet)
		return sheet.error();
	if (Status s = writePng(*sheet, contactSheet); !s)
		return outputs_.explain(s.error());
	if (Status s = outputs_.commit(); !s)
		return s;
	for (const fs::path &p : toRemove_) {
		std::error_code ec;
		if (fs::remove(p, ec)) {
			++removed_;
		} else if (ec) {
			TH_LOG(LabellingFolder, Warning)
			        << p.string() << ": cannot remove: " << ec.message();
			notRemoved_.push_back(p.filename().string());
		}
	}
	return {};
}

std::vector<std::string> LabellingFolder::unvisited() const
{
	std::vector<std::string> names;
	for (const auto &[index, e] : earlier_)
		if (!e.visited)
			names.push_back(labelFrameStem(index) + (e.pts ? ".pts" : ".png"));
	return names;
}

} // namespace th
