#include "render/egl_context.h"

#include <cstring>
#include <map>
#include <mutex>
#include <sstream>
#include <utility>
#include <vector>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Egl)

namespace {

const char *eglErrorName(EGLint error)
{
	switch (error) {
	case EGL_SUCCESS:
		return "EGL_SUCCESS";
	case EGL_NOT_INITIALIZED:
		return "EGL_NOT_INITIALIZED";
	case EGL_BAD_ACCESS:
		return "EGL_BAD_ACCESS";
	case EGL_BAD_ALLOC:
		return "EGL_BAD_ALLOC";
	case EGL_BAD_ATTRIBUTE:
		return "EGL_BAD_ATTRIBUTE";
	case EGL_BAD_CONFIG:
		return "EGL_BAD_CONFIG";
	case EGL_BAD_CONTEXT:
		return "EGL_BAD_CONTEXT";
	case EGL_BAD_CURRENT_SURFACE:
		return "EGL_BAD_CURRENT_SURFACE";
	case EGL_BAD_DISPLAY:
		return "EGL_BAD_DISPLAY";
	case EGL_BAD_MATCH:
		return "EGL_BAD_MATCH";
	case EGL_BAD_NATIVE_PIXMAP:
		return "EGL_BAD_NATIVE_PIXMAP";
	case EGL_BAD_NATIVE_WINDOW:
		return "EGL_BAD_NATIVE_WINDOW";
	case EGL_BAD_PARAMETER:
		return "EGL_BAD_PARAMETER";
	case EGL_BAD_SURFACE:
		return "EGL_BAD_SURFACE";
	case EGL_CONTEXT_LOST:
		return "EGL_CONTEXT_LOST";
	default:
		return "unknown EGL error";
	}
}

std::string eglFault(const char *call)
{
	const EGLint error = eglGetError();
	std::ostringstream s;
	s << call << " failed: " << eglErrorName(error) << " (0x" << std::hex << error << ")";
	return s.str();
}

// Whole-token match in a space-separated extension string (one name can be a
// prefix of another: EGL_EXT_device_drm and EGL_EXT_device_drm_render_node).
bool hasExtension(const char *list, const char *name)
{
	if (!list)
		return false;
	const size_t n = std::strlen(name);
	for (const char *p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
		const bool startOk = p == list || p[-1] == ' ';
		const bool endOk = p[n] == '\0' || p[n] == ' ';
		if (startOk && endOk)
			return true;
	}
	return false;
}

// eglTerminate is not reference counted (EGL_KHR_display_reference is rare),
// and eglGetPlatformDisplay hands out the same EGLDisplay for the same native
// display: two contexts on one display must not terminate it under each other.
std::mutex displayMutex;
std::map<EGLDisplay, int> displayUsers;
int contextCount = 0; // all displays: eglReleaseThread once the last one goes

void acquireDisplay(EGLDisplay display)
{
	std::lock_guard lock(displayMutex);
	++displayUsers[display];
}

// A display that has drawn is left initialised when its last context goes,
// for the life of the process: Mesa 22.3 unloads its driver on eglTerminate
// with some of the driver's allocations still live (LeakSanitizer sees them
// from an unloaded module that no suppression can name), and initialising the
// same display again for the next context is cheap anyway. A display that
// gave no context (a candidate that failed) is terminated.
void releaseDisplay(EGLDisplay display, bool terminate)
{
	std::lock_guard lock(displayMutex);
	auto it = displayUsers.find(display);
	if (it == displayUsers.end() || --it->second > 0)
		return;
	displayUsers.erase(it);
	if (terminate)
		eglTerminate(display);
}

struct Candidate {
	std::string platform; // "device" or "surfaceless"
	std::string device;   // DRM node, "software" or ""
	EGLDisplay display = EGL_NO_DISPLAY;
	std::string fault; // when no display could be obtained at all
};

// The EGL devices, GPUs (with their DRM node) before Mesa's software device.
void enumerateDevices(PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay,
                      std::vector<Candidate> &gpus, std::vector<Candidate> &software,
                      std::vector<std::string> &attempts)
{
	auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(
	        eglGetProcAddress("eglQueryDevicesEXT"));
	auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
	        eglGetProcAddress("eglQueryDeviceStringEXT"));
	if (!queryDevices || !queryDeviceString) {
		attempts.push_back("device: eglQueryDevicesEXT is missing");
		return;
	}
	EGLint count = 0;
	if (!queryDevices(0, nullptr, &count)) {
		attempts.push_back("device: " + eglFault("eglQueryDevicesEXT"));
		return;
	}
	std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
	if (count > 0 && !queryDevices(count, devices.data(), &count)) {
		attempts.push_back("device: " + eglFault("eglQueryDevicesEXT"));
		return;
	}
	devices.resize(static_cast<size_t>(count));
	if (devices.empty())
		attempts.push_back("device: no EGL devices");
	for (EGLDeviceEXT device : devices) {
		const char *extensions = queryDeviceString(device, EGL_EXTENSIONS);
		Candidate c;
		c.platform = "device";
		if (hasExtension(extensions, "EGL_MESA_device_software")) {
			c.device = "software";
		} else {
			const char *node = nullptr;
			if (hasExtension(extensions, "EGL_EXT_device_drm_render_node"))
				node = queryDeviceString(device, EGL_DRM_RENDER_NODE_FILE_EXT);
			if (!node && hasExtension(extensions, "EGL_EXT_device_drm"))
				node = queryDeviceString(device, EGL_DRM_DEVICE_FILE_EXT);
			c.device = node ? node : "unnamed device";
		}
		c.display = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
		if (c.display == EGL_NO_DISPLAY)
			c.fault = eglFault("eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT)");
		(c.device == "software" ? software : gpus).push_back(c);
	}
}

} // namespace

Result<std::unique_ptr<EglContext>> EglContext::create(const EglOptions &options)
{
	const std::string &want = options.platform;
	if (want != "auto" && want != "device" && want != "surfaceless")
		return Error(ErrorCode::InvalidArgument,
		             "EGL platform '" + want +
		                     "' is not one of auto, device and surfaceless");

	std::vector<std::string> attempts;
	const char *clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
	auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
	        eglGetProcAddress("eglGetPlatformDisplayEXT"));
	if (!clientExtensions || !hasExtension(clientExtensions, "EGL_EXT_platform_base") ||
	    !getPlatformDisplay)
		return Error(ErrorCode::Unsupported,
		             "EGL has no EGL_EXT_platform_base (eglGetPlatformDisplayEXT): "
		             "no offscreen display without a window system (" +
		                     eglFault("eglQueryString(EGL_EXTENSIONS)") + ")");

	std::vector<Candidate> gpus, software, surfaceless;
	if (want != "surfaceless") {
		if (hasExtension(clientExtensions, "EGL_EXT_device_enumeration") &&
		    hasExtension(clientExtensions, "EGL_EXT_platform_device"))
			enumerateDevices(getPlatformDisplay, gpus, software, attempts);
		else
			attempts.push_back("device: no EGL_EXT_device_enumeration and "
			                   "EGL_EXT_platform_device");
	}
	if (want != "device") {
		Candidate c;
		c.platform = "surfaceless";
		if (!hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless")) {
			c.fault = "no EGL_MESA_platform_surfaceless";
		} else {
			c.display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA,
			                               EGL_DEFAULT_DISPLAY, nullptr);
			if (c.display == EGL_NO_DISPLAY)
				c.fault = eglFault("eglGetPlatformDisplayEXT("
				                   "EGL_PLATFORM_SURFACELESS_MESA)");
		}
		surfaceless.push_back(c);
	}
	// Software rendering through the device platform and through the
	// surfaceless one is the same llvmpipe; surfaceless comes first because
	// it is what Mesa documents for headless use.
	std::vector<Candidate> order = gpus;
	order.insert(order.end(), surfaceless.begin(), surfaceless.end());
	order.insert(order.end(), software.begin(), software.end());

	for (const Candidate &c : order) {
		const std::string label = c.platform + (c.device.empty() ? "" : " " + c.device);
		if (!c.fault.empty()) {
			attempts.push_back(label + ": " + c.fault);
			continue;
		}
		std::unique_ptr<EglContext> ctx(new EglContext);
		ctx->platform_ = c.platform;
		ctx->device_ = c.device;
		ctx->display_ = c.display;
		acquireDisplay(c.display);
		auto fail = [&](const std::string &why) {
			attempts.push_back(label + ": " + why);
			ctx->release();
		};

		EGLint major = 0, minor = 0;
		if (!eglInitialize(c.display, &major, &minor)) {
			fail(eglFault("eglInitialize"));
			continue;
		}
		const char *extensions = eglQueryString(c.display, EGL_EXTENSIONS);
		if (!hasExtension(extensions, "EGL_KHR_surfaceless_context")) {
			fail("no EGL_KHR_surfaceless_context");
			continue;
		}
		if (!eglBindAPI(EGL_OPENGL_ES_API)) {
			fail(eglFault("eglBindAPI(EGL_OPENGL_ES_API)"));
			continue;
		}
		// We never make a surface, so any ES3 config will do; without
		// EGL_KHR_no_config_context one has to be named.
		EGLConfig config = EGL_NO_CONFIG_KHR;
		if (!hasExtension(extensions, "EGL_KHR_no_config_context")) {
			const EGLint attribs[] = { EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT,
				                   EGL_SURFACE_TYPE, EGL_DONT_CARE, EGL_NONE };
			EGLint n = 0;
			if (!eglChooseConfig(c.display, attribs, &config, 1, &n) || n < 1) {
				fail(n < 1 ? "no OpenGL ES 3 config" : eglFault("eglChooseConfig"));
				continue;
			}
		}
		const EGLint contextAttribs[] = { EGL_CONTEXT_MAJOR_VERSION, 3,
			                          EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE };
		EGLContext context =
		        eglCreateContext(c.display, config, EGL_NO_CONTEXT, contextAttribs);
		if (context == EGL_NO_CONTEXT) {
			fail(eglFault("eglCreateContext(OpenGL ES 3.0)"));
			continue;
		}
		ctx->context_ = context;
		if (!eglMakeCurrent(c.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
			fail(eglFault("eglMakeCurrent(EGL_NO_SURFACE)"));
			continue;
		}
		const auto *renderer = reinterpret_cast<const char *>(glGetString(GL_RENDERER));
		const auto *version = reinterpret_cast<const char *>(glGetString(GL_VERSION));
		if (!renderer || !version) {
			fail("glGetString(GL_RENDERER) returned nothing");
			continue;
		}
		ctx->renderer_ = renderer;
		ctx->version_ = version;
		{
			std::lock_guard lock(displayMutex);
			++contextCount;
		}
		TH_LOG(Egl, Info) << "OpenGL ES through EGL " << major << "." << minor << " ("
		                  << label << "): " << ctx->renderer_ << ", " << ctx->version_;
		return ctx;
	}

	std::string message = "no OpenGL ES 3 context through EGL (platform " + want + "); tried:";
	if (attempts.empty())
		message += " nothing";
	for (size_t i = 0; i < attempts.size(); ++i)
		message += (i ? "; " : " ") + attempts[i];
	return Error(ErrorCode::Unsupported, message);
}

EglContext::~EglContext()
{
	release();
}

EglContext::EglContext(EglContext &&other) noexcept
        : display_(other.display_), context_(other.context_), renderer_(std::move(other.renderer_)),
          version_(std::move(other.version_)), platform_(std::move(other.platform_)),
          device_(std::move(other.device_))
{
	other.display_ = nullptr;
	other.context_ = nullptr;
}

EglContext &EglContext::operator=(EglContext &&other) noexcept
{
	if (this != &other) {
		release();
		display_ = std::exchange(other.display_, nullptr);
		context_ = std::exchange(other.context_, nullptr);
		renderer_ = std::move(other.renderer_);
		version_ = std::move(other.version_);
		platform_ = std::move(other.platform_);
		device_ = std::move(other.device_);
	}
	return *this;
}

void EglContext::release()
{
	if (!display_)
		return;
	const bool counted = !renderer_.empty() && context_;
	if (context_) {
		if (eglGetCurrentContext() == context_)
			eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
		eglDestroyContext(display_, context_);
		context_ = nullptr;
	}
	releaseDisplay(display_, !counted);
	display_ = nullptr;
	// The thread's EGL state (its current API, last error) is freed by
	// eglReleaseThread; only when no other context of ours may be current.
	bool last = false;
	if (counted) {
		std::lock_guard lock(displayMutex);
		last = --contextCount == 0;
	}
	if (last)
		eglReleaseThread();
}

Status EglContext::makeCurrent()
{
	if (!context_)
		return Error(ErrorCode::InvalidArgument, "EGL context: empty (moved from)");
	if (eglGetCurrentContext() == context_)
		return {};
	// The bound API is per thread: this may be a thread that never chose one.
	eglBindAPI(EGL_OPENGL_ES_API);
	if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
		return Error(ErrorCode::Device,
		             "EGL context (" + platform_ + "): " + eglFault("eglMakeCurrent"));
	return {};
}

void EglContext::doneCurrent()
{
	if (isCurrent())
		eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
	// EGL keeps state per thread (Mesa's and glvnd's) until eglReleaseThread:
	// without it, a render thread that ends leaks it.
	eglReleaseThread();
}

bool EglContext::isCurrent() const
{
	return context_ && eglGetCurrentContext() == context_;
}

} // namespace th
