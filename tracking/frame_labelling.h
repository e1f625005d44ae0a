#pragma once

// `talkinghead label`: choose the frames of a video to label by hand (Section
// 3: about 30 covering the range of mouth shapes), propose their landmarks
// with dlib's 68-point predictor, and write them into a labelling folder
// (tracking/labelling_folder.h) with a contact sheet to review. The video is
// read twice rather than kept: 5,000 frames of 360x288 would be 1.5 GB.

#include <string>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

struct LabellingOptions {
	int count = 30;
	bool proposals = true; // dlib's landmarks for each chosen frame
};

struct LabellingReport {
	int frames = 0;     // in the video
	int facesFound = 0; // frames where the detector found a face (what is chosen among)
	int chosen = 0;
	int proposed = 0;                    // chosen frames given dlib's landmarks
	std::vector<std::string> kept;       // earlier .pts files that are the user's
	std::vector<std::string> unvisited;  // earlier files past the video's end
	std::vector<std::string> notRemoved; // earlier files that could not be removed
	int removed = 0;
	fs::path contactSheet;
};

Result<LabellingReport> labelVideo(const std::string &videoUri, const fs::path &out,
                                   const LabellingOptions &options);

} // namespace th
