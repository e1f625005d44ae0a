#pragma once

// --preview: the output frames in a window on the desktop, what the speaker
// watches while talking (the avatar, or the camera with the fitted mesh beside
// it). A sink like the others, on its own thread.
//
// The window is drawn with Xlib (XPutImage of the very frame the other sinks
// get), not through an EGL window surface: the avatar's renderer stays
// off-screen on its own thread, unbound to a display and its refresh, and the
// window shows exactly what the MP4 gets. It works alike on a desktop, over
// ssh -X and under Xvfb; a Wayland desktop shows it through XWayland.
//
// Closing the window (its close button, q or Escape) is the user asking to
// stop: closed() says so, for the command to end the run. A display that goes
// away ends this sink with an error, never the process (Xlib's default
// handlers would exit).

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "live/live_sink.h"
#include "platform/error.h"

namespace th {

class PreviewWindow : public LiveSink
{
public:
	// A window of `size` titled `title` on the display DISPLAY names. An
	// error names the display, or says that DISPLAY is not set.
	static Result<std::unique_ptr<PreviewWindow>> open(cv::Size size, const std::string &title);
	~PreviewWindow() override;
	PreviewWindow(const PreviewWindow &) = delete;
	PreviewWindow &operator=(const PreviewWindow &) = delete;

	const std::string &name() const override { return name_; }
	Status consume(const OutputFrame &frame) override;
	Status finish() override;

	// The user closed the window. Thread-safe.
	bool closed() const { return closed_.load(); }
	// The X window's id, for tests that look at it.
	unsigned long windowId() const;

	struct X;

private:
	PreviewWindow(std::unique_ptr<X> x, cv::Size size);
	// Handles what the window was sent: a close, a key, an expose.
	void pumpEvents();
	void draw();

	std::unique_ptr<X> x_;
	cv::Size size_;
	std::string name_ = "--preview";
	std::vector<uint8_t> pixels_; // the frame in the window's pixel layout
	std::atomic<bool> closed_{ false };
	bool drawn_ = false;
};

} // namespace th
