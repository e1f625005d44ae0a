#pragma once

// The project's default avatar (Section 5.1, Figures 3 and 4): a dense generic face
// mesh adapted to a model's mean shape, with plausible depth, joined to a head
// and a neck-and-shoulders bust that are not face.
//
// Layout, in mesh units (metres at the default face width), right-handed, y up,
// the face looking down +z:
// - x, y of the face are the reference frame through a similarity (the
//   landmarks' bounding-box centre at x = y = 0, their x extent = faceWidth, the
//   frame's y flipped); z = 0 is the plane of the ears, where the head's front
//   (a height field over x, y) meets its back, so a yaw about the y axis turns the
//   head about the neck.
// - The head's front is one triangulation: landmarks (the constrained vertices),
//   points on the landmark hull and a hexagonal grid inside it are face (the hull
//   holds the mouth's inside, so the dynamic texture shows the teeth); outside the
//   hull the same surface goes on as forehead, temples, cheeks and jaw underside,
//   sharing the hull's vertices, so nothing tears when the face deforms. Rings of
//   vertices carry it round to the ears, and the back of the skull closes it.
// - Depth: a superellipsoid (flat front, sides curving back), plus for "ibug68"
//   a nose ridge and tip, nostril wings, eye sockets with the eyeballs, brow
//   ridges, lips and chin placed from the mean shape's landmarks. Other schemes
//   get the superellipsoid alone.
// - Neck and shoulders: a loft of superelliptic sections from inside the head
//   down to the chest, a separate static piece (it meets the head inside the
//   skull, where it is never seen).
// Colours: skin on the face, neck and the head below the hairline, hair above
// it and on the back of the head, shirt below the collar.

#include <string>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "render/avatar_mesh.h"
#include "tracking/similarity_transform.h"

namespace th {

struct AvatarOptions {
	// The landmarks' x extent in mesh units (0.14: metres for a typical face).
	double faceWidth = 0.14;
	// About how many face vertices (the grid's density follows from it).
	int faceVertices = 5000;
	// RGB in [0, 1]; set skin from the model's mean appearance for a seamless
	// look, or leave it to show the face's edge as Figure 4 does.
	cv::Vec3f skinRgb{ 0.80f, 0.62f, 0.52f };
	cv::Vec3f hairRgb{ 0.20f, 0.14f, 0.10f };
	cv::Vec3f shirtRgb{ 0.20f, 0.28f, 0.45f };
};

// `referenceMean`: the model's mean shape in reference-frame pixels (2N);
// `referenceSize`: the frame (the shape must lie in it); `pointScheme`: the
// landmark markup ("ibug68" places the facial features; it then needs N = 68).
Result<AvatarMesh> generateAvatar(const ShapeVector &referenceMean, cv::Size referenceSize,
                                  const std::string &pointScheme,
                                  const AvatarOptions &options = {});

} // namespace th
