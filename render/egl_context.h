#pragma once

// An offscreen OpenGL ES 3.0 context through EGL, with no window system: the
// avatar of Section 5.1 is rendered into framebuffer objects and read back for
// encoding, so no surface is ever made (EGL_KHR_surfaceless_context).
//
// Two ways to a display are tried: an EGL device (EGL_EXT_device_enumeration
// and EGL_EXT_platform_device: a GPU's DRM device, where there is one) and
// Mesa's surfaceless platform (EGL_MESA_platform_surfaceless: llvmpipe on a
// machine without a GPU). Mesa's software device (EGL_MESA_device_software)
// is used only when nothing else gives a context.
//
// A context is current on one thread at a time: create() makes it current on
// the calling thread; makeCurrent() moves it to another one (the render
// thread). The EGL types stay out of this header (they are opaque pointers).

#include <memory>
#include <string>

#include "platform/error.h"

namespace th {

struct EglOptions {
	// "auto" (a GPU device, then surfaceless, then Mesa's software device),
	// "device" (EGL devices only, a GPU's before the software one) or
	// "surfaceless".
	std::string platform = "auto";
};

class EglContext
{
public:
	// Errors: InvalidArgument for an unknown platform; Unsupported when no way
	// gives an OpenGL ES 3 context: the message names every attempt and the
	// EGL error it ended with.
	static Result<std::unique_ptr<EglContext>> create(const EglOptions &options = {});
	// Releases the context. Its display stays initialised for the next context
	// (egl_context.cpp says why).
	~EglContext();

	EglContext(const EglContext &) = delete;
	EglContext &operator=(const EglContext &) = delete;
	// A moved-from context is empty: valid() is false, and destroying it does
	// nothing.
	EglContext(EglContext &&other) noexcept;
	EglContext &operator=(EglContext &&other) noexcept;

	bool valid() const { return context_ != nullptr; }
	// Makes the context current on the calling thread (a no-op when it is).
	// Fails (Device, EGL_BAD_ACCESS) while it is current on another thread:
	// that thread calls doneCurrent() first.
	Status makeCurrent();
	// Makes no context current on the calling thread, and frees the thread's
	// EGL state (eglReleaseThread): a thread that is done rendering calls it
	// before it hands the context on or ends.
	void doneCurrent();
	bool isCurrent() const;

	// GL_RENDERER ("llvmpipe (LLVM 15.0.6, 256 bits)", or the GPU's name).
	const std::string &glRenderer() const { return renderer_; }
	// GL_VERSION ("OpenGL ES 3.2 Mesa 22.3.6").
	const std::string &version() const { return version_; }
	// How the display was obtained: "device" or "surfaceless", and for a
	// device its DRM node or "software".
	const std::string &platform() const { return platform_; }
	const std::string &device() const { return device_; }

private:
	EglContext() = default;
	void release();

	void *display_ = nullptr; // EGLDisplay
	void *context_ = nullptr; // EGLContext
	std::string renderer_;
	std::string version_;
	std::string platform_;
	std::string device_;
};

} // namespace th
