#include <thread>

#include <GLES3/gl3.h>
#include <gtest/gtest.h>

#include "render/egl_context.h"

namespace th {
namespace {

// Without Mesa (or any EGL that gives an ES 3 context) these tests skip, saying
// why: that message is what the error reports.
#define TH_EGL_OR_SKIP(var, options)                                                               \
	auto var##Result = EglContext::create(options);                                            \
	if (!var##Result)                                                                          \
		GTEST_SKIP() << var##Result.error().message();                                     \
	std::unique_ptr<EglContext> var = std::move(*var##Result)

std::string currentRenderer()
{
	const auto *s = reinterpret_cast<const char *>(glGetString(GL_RENDERER));
	return s ? s : "";
}

TEST(EglContext, MakesAnOpenGlEs3ContextAndNamesTheRenderer)
{
	TH_EGL_OR_SKIP(ctx, EglOptions{});
	EXPECT_TRUE(ctx->valid());
	EXPECT_TRUE(ctx->isCurrent());
	EXPECT_FALSE(ctx->glRenderer().empty());
	EXPECT_EQ(ctx->glRenderer(), currentRenderer());
	EXPECT_NE(ctx->version().find("OpenGL ES 3"), std::string::npos) << ctx->version();
	EXPECT_TRUE(ctx->platform() == "device" || ctx->platform() == "surfaceless");
	GLint major = 0;
	glGetIntegerv(GL_MAJOR_VERSION, &major);
	EXPECT_GE(major, 3);
	EXPECT_TRUE(ctx->makeCurrent().ok());
}

TEST(EglContext, RendersIntoAFramebufferWithoutASurface)
{
	TH_EGL_OR_SKIP(ctx, EglOptions{});
	GLuint fb = 0, rb = 0;
	glGenFramebuffers(1, &fb);
	glBindFramebuffer(GL_FRAMEBUFFER, fb);
	glGenRenderbuffers(1, &rb);
	glBindRenderbuffer(GL_RENDERBUFFER, rb);
	glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 4, 4);
	glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
	ASSERT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER),
	          static_cast<GLenum>(GL_FRAMEBUFFER_COMPLETE));
	glClearColor(1.0f, 0.5f, 0.0f, 1.0f);
	glClear(GL_COLOR_BUFFER_BIT);
	uint8_t pixel[4] = {};
	glReadPixels(1, 1, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
	EXPECT_EQ(pixel[0], 255);
	EXPECT_NEAR(pixel[1], 128, 1);
	EXPECT_EQ(pixel[2], 0);
	glDeleteRenderbuffers(1, &rb);
	glDeleteFramebuffers(1, &fb);
	EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST(EglContext, UnknownPlatformIsAnInvalidArgument)
{
	EglOptions options;
	options.platform = "x11";
	auto ctx = EglContext::create(options);
	ASSERT_FALSE(ctx.ok());
	EXPECT_EQ(ctx.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(ctx.error().message().find("x11"), std::string::npos);
}

TEST(EglContext, EachPlatformGivesAContextOrSaysWhatItTried)
{
	for (const char *platform : { "surfaceless", "device" }) {
		EglOptions options;
		options.platform = platform;
		auto ctx = EglContext::create(options);
		if (ctx) {
			EXPECT_EQ((*ctx)->platform(), platform);
			EXPECT_FALSE((*ctx)->glRenderer().empty());
			if (std::string(platform) == "device") {
				EXPECT_FALSE((*ctx)->device().empty());
			}
		} else {
			EXPECT_EQ(ctx.error().code(), ErrorCode::Unsupported);
			EXPECT_NE(ctx.error().message().find(platform), std::string::npos)
			        << ctx.error().message();
		}
	}
}

// eglTerminate is not reference counted: two contexts on the one display must
// survive each other.
TEST(EglContext, TwoContextsOutliveEachOther)
{
	TH_EGL_OR_SKIP(first, EglOptions{});
	TH_EGL_OR_SKIP(second, EglOptions{});
	EXPECT_TRUE(second->isCurrent());
	EXPECT_FALSE(first->isCurrent());
	first.reset();
	ASSERT_TRUE(second->makeCurrent().ok());
	EXPECT_EQ(currentRenderer(), second->glRenderer());
	// Still usable: it makes and frees a texture (there is no default
	// framebuffer to clear without a surface).
	GLuint texture = 0;
	glGenTextures(1, &texture);
	glBindTexture(GL_TEXTURE_2D, texture);
	const uint8_t pixel[4] = { 1, 2, 3, 4 };
	glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
	glDeleteTextures(1, &texture);
	EXPECT_NE(texture, 0u);
	EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST(EglContext, MovingLeavesAnEmptyContext)
{
	TH_EGL_OR_SKIP(ctx, EglOptions{});
	const std::string renderer = ctx->glRenderer();
	EglContext moved(std::move(*ctx));
	EXPECT_FALSE(ctx->valid());
	EXPECT_FALSE(ctx->makeCurrent().ok());
	EXPECT_TRUE(moved.valid());
	EXPECT_EQ(moved.glRenderer(), renderer);
	EXPECT_TRUE(moved.makeCurrent().ok());
	ctx.reset(); // destroying the empty one leaves the moved one alone
	EXPECT_TRUE(moved.isCurrent());
	EXPECT_EQ(currentRenderer(), renderer);
}

TEST(EglContext, MovesToAnotherThread)
{
	TH_EGL_OR_SKIP(ctx, EglOptions{});
	// A context is current on one thread at a time: hand it over.
	ctx->doneCurrent();
	EXPECT_FALSE(ctx->isCurrent());
	std::string seen;
	bool madeCurrent = false;
	std::thread render([&] {
		madeCurrent = ctx->makeCurrent().ok();
		seen = currentRenderer();
		ctx->doneCurrent();
	});
	render.join();
	EXPECT_TRUE(madeCurrent);
	EXPECT_EQ(seen, ctx->glRenderer());
	EXPECT_TRUE(ctx->makeCurrent().ok());
}

} // namespace
} // namespace th
