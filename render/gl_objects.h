#pragma once

// OpenGL ES objects owned as values: each holds one GL name, deletes it when
// destroyed or replaced, and moves but does not copy. GL names belong to the
// context they were made in, so an owner destroys its objects while that
// context is current (AvatarRenderer makes it current in its destructor).

#include <utility>

#include <GLES3/gl3.h>

namespace th {

namespace gl_detail {

// One deleter per kind of object (GL has a function for each).
struct DeleteShader {
	void operator()(GLuint n) const { glDeleteShader(n); }
};
struct DeleteProgram {
	void operator()(GLuint n) const { glDeleteProgram(n); }
};
struct DeleteBuffer {
	void operator()(GLuint n) const { glDeleteBuffers(1, &n); }
};
struct DeleteVertexArray {
	void operator()(GLuint n) const { glDeleteVertexArrays(1, &n); }
};
struct DeleteFramebuffer {
	void operator()(GLuint n) const { glDeleteFramebuffers(1, &n); }
};
struct DeleteRenderbuffer {
	void operator()(GLuint n) const { glDeleteRenderbuffers(1, &n); }
};
struct DeleteTexture {
	void operator()(GLuint n) const { glDeleteTextures(1, &n); }
};

} // namespace gl_detail

template <typename Delete>
class GlObject
{
public:
	GlObject() = default;
	explicit GlObject(GLuint name) : name_(name) {}
	~GlObject() { reset(); }
	GlObject(GlObject &&other) noexcept : name_(std::exchange(other.name_, 0)) {}
	GlObject &operator=(GlObject &&other) noexcept
	{
		if (this != &other) {
			reset();
			name_ = std::exchange(other.name_, 0);
		}
		return *this;
	}
	GlObject(const GlObject &) = delete;
	GlObject &operator=(const GlObject &) = delete;

	GLuint get() const { return name_; }
	explicit operator bool() const { return name_ != 0; }
	void reset(GLuint name = 0)
	{
		if (name_)
			Delete()(name_);
		name_ = name;
	}

private:
	GLuint name_ = 0;
};

using GlShader = GlObject<gl_detail::DeleteShader>;
using GlProgram = GlObject<gl_detail::DeleteProgram>;
using GlBuffer = GlObject<gl_detail::DeleteBuffer>;
using GlVertexArray = GlObject<gl_detail::DeleteVertexArray>;
using GlFramebuffer = GlObject<gl_detail::DeleteFramebuffer>;
using GlRenderbuffer = GlObject<gl_detail::DeleteRenderbuffer>;
using GlTexture = GlObject<gl_detail::DeleteTexture>;

// A new object of each kind that has a glGen function.
template <typename Object>
Object makeGlObject(decltype(&glGenBuffers) generate)
{
	GLuint n = 0;
	generate(1, &n);
	return Object(n);
}
inline GlBuffer makeGlBuffer()
{
	return makeGlObject<GlBuffer>(glGenBuffers);
}
inline GlVertexArray makeGlVertexArray()
{
	return makeGlObject<GlVertexArray>(glGenVertexArrays);
}
inline GlFramebuffer makeGlFramebuffer()
{
	return makeGlObject<GlFramebuffer>(glGenFramebuffers);
}
inline GlRenderbuffer makeGlRenderbuffer()
{
	return makeGlObject<GlRenderbuffer>(glGenRenderbuffers);
}
inline GlTexture makeGlTexture()
{
	return makeGlObject<GlTexture>(glGenTextures);
}

} // namespace th
