#pragma once

// The folder `talkinghead label` fills for a person to correct: the chosen
// frames as frame_NNNNNN.png, dlib's proposals beside them as
// frame_NNNNNN.pts, and contact_sheet.png. It is the user's labelling
// workspace as much as our output, so a rerun (another --count, another
// video's folder by mistake, a newer dlib) must never replace a .pts that
// someone has corrected.
//
// The rule: an earlier .pts is ours to replace or remove only when it is
// exactly the proposal this run makes for that frame, that is, a proposal
// nobody touched. Any other .pts is the user's, and it is kept with its frame;
// the contact sheet shows the user's points. A frame image that is not the
// video's frame of that number means the folder labels another video, and the
// run is refused before anything is written. The new files are staged and
// committed together (OutputSet), and the untouched leftovers of an earlier
// run that this run did not choose are removed only after the commit: a
// failure part-way changes nothing. Files with other names are left alone.

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/file.h"
#include "platform/output_set.h"

namespace th {

// "frame_000042" for frame 42.
std::string labelFrameStem(int64_t index);

class LabellingFolder
{
public:
	// Scans `dir` for an earlier run's files; creates it when absent.
	static Result<std::unique_ptr<LabellingFolder>> open(const fs::path &dir);

	const fs::path &dir() const { return dir_; }
	// Whether an earlier run left a file for frame `index`: the frame must
	// then be given to addFrame() even when it is not chosen.
	bool hasEarlier(int64_t index) const { return earlier_.count(index) != 0; }

	// Frame `index` of the video, chosen by this run or not, with this run's
	// proposal for it (`proposed` false: proposals are off, so no earlier .pts
	// can be told apart from a corrected one; an empty proposal: no face was
	// found). Returns the landmarks the frame's label holds after the run:
	// the user's when kept, else the proposal.
	Result<std::vector<double>> addFrame(int64_t index, const cv::Mat &image, bool chosen,
	                                     bool proposed, std::span<const double> proposal);

	// Writes the contact sheet, commits every staged file and then removes
	// the untouched leftovers. A leftover that cannot be removed is listed in
	// notRemoved(), not an error: the run's own outputs are in place.
	Status commit(const cv::Mat &contactSheet);

	// The earlier .pts files kept because they are not this run's proposal.
	const std::vector<std::string> &kept() const { return kept_; }
	// Earlier files removed: untouched proposals, and frames, not chosen now.
	int removed() const { return removed_; }
	const std::vector<std::string> &notRemoved() const { return notRemoved_; }
	// Earlier frames addFrame() was never given (past the video's end), left as they were.
	std::vector<std::string> unvisited() const;

private:
	struct Earlier {
		bool png = false;
		bool pts = false;
		bool visited = false;
	};
	explicit LabellingFolder(fs::path dir) : dir_(std::move(dir)) {}

	fs::path dir_;
	std::map<int64_t, Earlier> earlier_;
	OutputSet outputs_;
	std::vector<fs::path> toRemove_;
	std::vector<std::string> kept_;
	std::vector<std::string> notRemoved_;
	int removed_ = 0;
};

} // namespace th
