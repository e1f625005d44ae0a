#pragma once

// The frames of a synthesised utterance in the layout asked for (Section 5
// and 5.1): the 2D frame (the shape-normalised image warped onto the
// synthesised landmarks over a background), the avatar driven by the same
// parameters, or both side by side at the avatar's height. It joins synthesis
// and the avatar, which know nothing of each other, as the live process does.

#include <cstddef>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "platform/error.h"
#include "render/avatar_video.h"
#include "synth/synthesised_face.h"
#include "synth/synthesiser.h"

namespace th {

class SynthesisComposer
{
public:
	// Borrows all three; `avatar` null: the 2D frame alone. `fps` paces the
	// avatar's pose sweep.
	SynthesisComposer(SynthesisedFace &face, const cv::Mat &background, AvatarVideo *avatar,
	                  bool sideBySide, double fps)
	        : face_(face), background_(background), avatar_(avatar), sideBySide_(sideBySide),
	          fps_(fps)
	{}

	cv::Size size() const;
	// Frame `f` of `s` into `out` (reused when it has the size).
	Status compose(const Synthesis &s, size_t f, cv::Mat &out);

private:
	int scaledWidth() const;

	SynthesisedFace &face_;
	const cv::Mat &background_;
	AvatarVideo *avatar_;
	bool sideBySide_;
	double fps_;
	Eigen::VectorXd bs_;
	cv::Mat texture_, avatarFrame_, flat_, flatScaled_;
};

} // namespace th
