#pragma once

// A VMC protocol performer (protocol.vmc.info): OSC 1.0 over UDP to a marionette
// such as VSeeFace, VTube Studio or Warudo, one bundle per frame, as VSeeFace's
// author asks. A bundle holds /VMC/Ext/OK, /VMC/Ext/T, /VMC/Ext/Root/Pos, the head
// bone's /VMC/Ext/Bone/Pos, one /VMC/Ext/Blend/Val per ARKit blendshape, then
// /VMC/Ext/Blend/Apply.
//
// The OSC bytes are written into a buffer allocated once (liblo's message objects
// allocate per message, and a frame holds twenty), and sent on a connected,
// non-blocking UDP socket: send() never waits for the network, and a receiver
// that is absent or refuses is counted, never fatal.
//
// Head pose: the tracker's 2D similarity has only in-plane rotation (roll), so
// the head bone turns about Unity's z axis alone, by the quaternion
// (0, 0, sin(r/2), cos(r/2)). Unity is left-handed (x right, y up, z forward) and
// a humanoid faces +z, so a receiver's camera looks at its face along -z, from
// where a positive turn about z is clockwise on screen; so is a positive image
// angle (y down). Hence r is the image angle itself, and the avatar tilts on
// screen the way the subject tilts in the image. Yaw and pitch are not tracked and
// are sent as zero.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "live/blendshapes.h"
#include "platform/error.h"

namespace th {

struct VmcFrame {
	double seconds = 0;     // /VMC/Ext/T: the frame's time
	double rollRadians = 0; // the head's in-plane angle in the image (y down)
	// The head bone's local position (metres); receivers that take only the
	// bones' rotations from a performer ignore it.
	std::array<float, 3> headPosition{ 0.0f, 0.0f, 0.0f };
	BlendshapeWeights blendshapes;
};

class VmcSender
{
public:
	// `destination` is HOST:PORT ("127.0.0.1:39539", "[::1]:39539", "pc.local:39539").
	// Resolves the host now (InvalidArgument for a malformed destination, NotFound
	// for a host that does not resolve, Io when no socket can be made).
	static Result<std::unique_ptr<VmcSender>> open(const std::string &destination);
	~VmcSender();
	VmcSender(const VmcSender &) = delete;
	VmcSender &operator=(const VmcSender &) = delete;

	// Sends one frame's bundle; false when it could not be sent (counted in
	// failed(), with the errno in lastErrno()). Never blocks, never allocates.
	bool send(const VmcFrame &frame);

	uint64_t sent() const { return sent_; }
	uint64_t failed() const { return failed_; }
	int lastErrno() const { return lastErrno_; }
	const std::string &destination() const { return destination_; }
	// The last bundle's bytes (tests and diagnostics).
	size_t lastBundleSize() const { return size_; }
	const char *lastBundle() const { return buffer_.data(); }

private:
	VmcSender(int fd, std::string destination);
	// Writes the bundle into buffer_; false if it would not fit.
	bool serialise(const VmcFrame &frame);

	int fd_ = -1;
	std::string destination_;
	std::vector<char> buffer_;
	size_t size_ = 0;
	uint64_t sent_ = 0;
	uint64_t failed_ = 0;
	int lastErrno_ = 0;
	int loggedErrno_ = 0;
};

} // namespace th
