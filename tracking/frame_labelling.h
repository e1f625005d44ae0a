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
#include "platform/landmarks_csv.h"

namespace th {

struct LabellingOptions {
	int count = 30;
	bool proposals = true; // dlib's landmarks for each chosen frame
	// A tracker's output for the video (track.csv, with confidence): choose the
	// frames the model explains worst instead of frames covering the appearance,
	// to extend a model where it is weakest.
	fs::path fromTrack;
	// With fromTrack: chosen frames are at least this many frames apart, so that
	// one laugh does not take every pick.
	int trackSpacing = 12;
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

// The `count` frames of `track` with the lowest confidence, no two closer than
// `spacing` frames, lowest first (ties: the earlier frame). InvalidArgument for
// a track without confidence.
Result<std::vector<int64_t>> weakestFrames(const LandmarkTable &track, int count, int spacing);

Result<LabellingReport> labelVideo(const std::string &videoUri, const fs::path &out,
                                   const LabellingOptions &options);

} // namespace th
