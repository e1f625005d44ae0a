#pragma once

// Regions of the iBUG 68-point markup (the default landmark order,
// ARCHITECTURE.md), for the few places that treat parts of the face
// differently: the jaw line and the mouth carry speech articulation, the eyes
// blink independently of it.

namespace th::ibug68 {

constexpr int kNumPoints = 68;

// Jaw line 0-16 and the outer (48-59) and inner (60-67) lips.
constexpr bool isJawOrMouth(int point)
{
	return (point >= 0 && point <= 16) || (point >= 48 && point < kNumPoints);
}

// Eyes 36-47.
constexpr bool isEye(int point)
{
	return point >= 36 && point <= 47;
}

// The inner lips' facing pairs, upper point first: (61, 67), (62, 66), (63, 65).
// Their distances are the mouth's aperture; all three are zero when the lips meet.
constexpr int kInnerLipPairs[3][2] = { { 61, 67 }, { 62, 66 }, { 63, 65 } };

} // namespace th::ibug68
