#include "live/preview_window.h"

#include <atomic>
#include <bit>
#include <cstdlib>
#include <cstring>

#include "platform/log.h"

// Xlib last: it defines Status, None, Bool and more as macros.
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <X11/keysym.h>
#undef Status
#undef None
#undef Bool

namespace th {

TH_LOG_DEFINE_CATEGORY(PreviewWindow)

namespace {

// Xlib's default handlers end the process on a protocol error or a lost
// connection. These record it instead, and the sink stops with an error.
std::atomic<bool> gDisplayLost{ false };
std::atomic<int> gLastError{ 0 };

int onIoError(Display *)
{
	gDisplayLost = true;
	return 0;
}

void onIoErrorExit(Display *, void *)
{
	// Returning (rather than exiting) makes the failing call return.
	gDisplayLost = true;
}

int onError(Display *, XErrorEvent *e)
{
	gLastError = e->error_code;
	return 0;
}

int shiftOf(unsigned long mask)
{
	return mask ? std::countr_zero(mask) : 0;
}

} // namespace

struct PreviewWindow::X {
	Display *display = nullptr;
	Window window = 0;
	GC gc = nullptr;
	XImage *image = nullptr;
	Atom deleteWindow = 0;
	int redShift = 16, greenShift = 8, blueShift = 0;
	bool swap = false; // the image's byte order is not this machine's

	~X()
	{
		if (image) {
			image->data = nullptr; // ours (PreviewWindow::pixels_), not Xlib's
			XDestroyImage(image);
		}
		if (display && !gDisplayLost) {
			if (gc)
				XFreeGC(display, gc);
			if (window)
				XDestroyWindow(display, window);
			XCloseDisplay(display);
		}
	}
};

Result<std::unique_ptr<PreviewWindow>> PreviewWindow::open(cv::Size size, const std::string &title)
{
	const char *name = std::getenv("DISPLAY");
	if (!name || !*name)
		return Error{ ErrorCode::Unsupported,
			      "--preview: no display: DISPLAY is not set (run on a desktop, over "
			      "ssh -X, or under xvfb-run)" };
	if (size.width <= 0 || size.height <= 0)
		return Error{ ErrorCode::InvalidArgument, "--preview: an empty frame size" };
	XSetErrorHandler(onError);
	XSetIOErrorHandler(onIoError);
	auto x = std::make_unique<X>();
	x->display = XOpenDisplay(nullptr);
	if (!x->display)
		return Error{
			ErrorCode::Device,
			std::string("--preview: cannot open the display ") + name +
			        " (is an X server running there, and may this user use it?)"
		};
	gDisplayLost = false;
	XSetIOErrorExitHandler(x->display, onIoErrorExit, nullptr);
	const int screen = DefaultScreen(x->display);
	Visual *visual = DefaultVisual(x->display, screen);
	const int depth = DefaultDepth(x->display, screen);
	if (visual->c_class != TrueColor || depth < 24)
		return Error{ ErrorCode::Unsupported,
			      std::string("--preview: display ") + name + " has a depth of " +
			              std::to_string(depth) + " bits, not 24-bit true colour" };
	x->window = XCreateSimpleWindow(
	        x->display, RootWindow(x->display, screen), 0, 0, static_cast<unsigned>(size.width),
	        static_cast<unsigned>(size.height), 0, BlackPixel(x->display, screen),
	        BlackPixel(x->display, screen));
	XStoreName(x->display, x->window, title.c_str());
	// A window of this size only: the frame is drawn one to one.
	XSizeHints *hints = XAllocSizeHints();
	if (hints) {
		hints->flags = PMinSize | PMaxSize;
		hints->min_width = hints->max_width = size.width;
		hints->min_height = hints->max_height = size.height;
		XSetWMNormalHints(x->display, x->window, hints);
		XFree(hints);
	}
	x->deleteWindow = XInternAtom(x->display, "WM_DELETE_WINDOW", False);
	XSetWMProtocols(x->display, x->window, &x->deleteWindow, 1);
	XSelectInput(x->display, x->window, ExposureMask | KeyPressMask | StructureNotifyMask);
	x->gc = XCreateGC(x->display, x->window, 0, nullptr);
	x->redShift = shiftOf(visual->red_mask);
	x->greenShift = shiftOf(visual->green_mask);
	x->blueShift = shiftOf(visual->blue_mask);

	std::unique_ptr<PreviewWindow> w(new PreviewWindow(std::move(x), size));
	X &xx = *w->x_;
	// 32 bits a pixel: what every 24-bit true-colour server takes for ZPixmap.
	w->pixels_.assign(static_cast<size_t>(size.width) * static_cast<size_t>(size.height) * 4,
	                  0);
	xx.image = XCreateImage(xx.display, visual, static_cast<unsigned>(depth), ZPixmap, 0,
	                        reinterpret_cast<char *>(w->pixels_.data()),
	                        static_cast<unsigned>(size.width),
	                        static_cast<unsigned>(size.height), 32, size.width * 4);
	if (!xx.image || xx.image->bits_per_pixel != 32)
		return Error{ ErrorCode::Unsupported,
			      std::string("--preview: display ") + name +
			              " does not take 32-bit pixels for a 24-bit image" };
	xx.swap =
	        (xx.image->byte_order == LSBFirst) != (std::endian::native == std::endian::little);
	XMapWindow(xx.display, xx.window);
	XFlush(xx.display);
	if (gDisplayLost)
		return Error{ ErrorCode::Device,
			      std::string("--preview: display ") + name + " went away" };
	TH_LOG(PreviewWindow, Info)
	        << "a " << size.width << "x" << size.height << " window on display " << name;
	return w;
}

PreviewWindow::PreviewWindow(std::unique_ptr<X> x, cv::Size size) : x_(std::move(x)), size_(size)
{}

PreviewWindow::~PreviewWindow() = default;

unsigned long PreviewWindow::windowId() const
{
	return x_ ? x_->window : 0;
}

void PreviewWindow::pumpEvents()
{
	X &x = *x_;
	while (!gDisplayLost && XPending(x.display) > 0) {
		XEvent e;
		XNextEvent(x.display, &e);
		switch (e.type) {
		case ClientMessage:
			if (static_cast<Atom>(e.xclient.data.l[0]) == x.deleteWindow)
				closed_ = true;
			break;
		case KeyPress: {
			const KeySym key = XLookupKeysym(&e.xkey, 0);
			if (key == XK_q || key == XK_Escape)
				closed_ = true;
			break;
		}
		case Expose:
			if (e.xexpose.count == 0 && drawn_)
				draw();
			break;
		default:
			break;
		}
	}
}

void PreviewWindow::draw()
{
	X &x = *x_;
	XPutImage(x.display, x.window, x.gc, x.image, 0, 0, 0, 0,
	          static_cast<unsigned>(size_.width), static_cast<unsigned>(size_.height));
	XFlush(x.display);
}

Status PreviewWindow::consume(const OutputFrame &frame)
{
	if (!x_)
		return {};
	pumpEvents();
	if (closed_)
		return {};
	if (frame.image.size() != size_ || frame.image.type() != CV_8UC3)
		return Error{ ErrorCode::InvalidArgument,
			      "--preview: a frame of another size than the window's" };
	// BGR to the server's pixel layout, into the image made at open: no
	// allocation a frame.
	const X &x = *x_;
	for (int r = 0; r < size_.height; ++r) {
		const uint8_t *in = frame.image.ptr<uint8_t>(r);
		uint8_t *out = pixels_.data() +
		               static_cast<size_t>(r) * static_cast<size_t>(size_.width) * 4;
		for (int c = 0; c < size_.width; ++c, in += 3, out += 4) {
			uint32_t p = (uint32_t{ in[2] } << x.redShift) |
			             (uint32_t{ in[1] } << x.greenShift) |
			             (uint32_t{ in[0] } << x.blueShift);
			if (x.swap)
				p = __builtin_bswap32(p);
			std::memcpy(out, &p, 4);
		}
	}
	draw();
	drawn_ = true;
	if (gDisplayLost)
		return Error{ ErrorCode::Device, "--preview: the display went away" };
	return {};
}

Status PreviewWindow::finish()
{
	const bool lost = gDisplayLost;
	x_.reset();
	if (lost)
		return Error{ ErrorCode::Device, "--preview: the display went away" };
	return {};
}

} // namespace th
