#include "render/avatar_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <GLES3/gl3.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <opencv2/imgproc.hpp>

#include "platform/log.h"
#include "render/seam_texcoords.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(AvatarRenderer)

namespace {

// Attribute locations, fixed in the shaders.
enum : GLuint { aPosition = 0, aNormal = 1, aColour = 2, aTexcoord = 3, aFace = 4 };

const char *const vertexShader = R"(#version 300 es
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec4 aColour;
layout(location = 3) in vec2 aTexcoord;
layout(location = 4) in float aFace;
uniform mat4 uModel;          // mesh -> view space (view * pose about the centre)
uniform mat4 uProjection; // uModel already holds the view
uniform mat3 uNormalMatrix;
out vec3 vNormal;
out vec3 vPosition;
out vec3 vColour;
out vec2 vTexcoord;
out float vFace;
void main()
{
	vec4 p = uModel * vec4(aPosition, 1.0);
	vPosition = p.xyz;
	vNormal = uNormalMatrix * aNormal;
	vColour = aColour.rgb;
	vTexcoord = aTexcoord;
	vFace = aFace;
	gl_Position = uProjection * p;
}
)";

// The face flag interpolates across the triangles that join face to head, so
// the seam blends texture into material instead of stepping.
const char *const fragmentShader = R"(#version 300 es
precision highp float;
uniform sampler2D uTexture;
uniform vec3 uLight; // towards the light, view space, unit
uniform float uAmbient;
uniform float uFaceLighting;
in vec3 vNormal;
in vec3 vPosition;
in vec3 vColour;
in vec2 vTexcoord;
in float vFace;
out vec4 fragColour;
void main()
{
	// Two-sided: the normal that faces the camera (at the origin), whatever
	// the triangles' winding.
	vec3 n = normalize(vNormal);
	if (dot(n, -vPosition) < 0.0)
		n = -n;
	float light = uAmbient + (1.0 - uAmbient) * max(dot(n, uLight), 0.0);
	vec3 material = vColour * light;
	vec3 face = texture(uTexture, vTexcoord).rgb * mix(1.0, light, uFaceLighting);
	fragColour = vec4(mix(material, face, clamp(vFace, 0.0, 1.0)), 1.0);
}
)";

struct StaticVertex {
	float colour[4];
	float texcoord[2];
	float face;
};

std::string glErrorText(GLenum e)
{
	switch (e) {
	case GL_INVALID_ENUM:
		return "GL_INVALID_ENUM";
	case GL_INVALID_VALUE:
		return "GL_INVALID_VALUE";
	case GL_INVALID_OPERATION:
		return "GL_INVALID_OPERATION";
	case GL_OUT_OF_MEMORY:
		return "GL_OUT_OF_MEMORY";
	case GL_INVALID_FRAMEBUFFER_OPERATION:
		return "GL_INVALID_FRAMEBUFFER_OPERATION";
	default:
		return "GL error " + std::to_string(e);
	}
}

Result<GlShader> compile(GLenum type, const char *source)
{
	GlShader shader(glCreateShader(type));
	const GLuint name = shader.get();
	glShaderSource(name, 1, &source, nullptr);
	glCompileShader(name);
	GLint ok = 0;
	glGetShaderiv(name, GL_COMPILE_STATUS, &ok);
	if (!ok) {
		char log[1024] = {};
		glGetShaderInfoLog(name, sizeof(log), nullptr, log);
		return Error(ErrorCode::Device,
		             std::string("avatar renderer: compiling the ") +
		                     (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
		                     " shader failed: " + log);
	}
	return shader;
}

} // namespace

Result<std::unique_ptr<AvatarRenderer>>
AvatarRenderer::create(EglContext &context, const AvatarMesh &mesh,
                       const std::vector<glm::vec2> &faceTexcoords, const cv::Mat &faceMask,
                       const RenderOptions &options)
{
	// What drawing relies on (AvatarMesh::validate() checks more, for files):
	// per-vertex arrays of the right length and indices that name vertices.
	const size_t n = mesh.numVertices();
	if (n == 0 || mesh.indices.empty() || mesh.indices.size() % 3 != 0)
		return Error(ErrorCode::InvalidArgument,
		             "avatar renderer: the mesh has no vertices or its " +
		                     std::to_string(mesh.indices.size()) +
		                     " indices are not whole triangles");
	if (mesh.face.size() != n || (!mesh.normals.empty() && mesh.normals.size() != n) ||
	    (!mesh.colours.empty() && mesh.colours.size() != n))
		return Error(ErrorCode::InvalidArgument,
		             "avatar renderer: the mesh's face flags, normals or colours are not "
		             "one per vertex (" +
		                     std::to_string(n) + " vertices)");
	if (*std::max_element(mesh.indices.begin(), mesh.indices.end()) >= n)
		return Error(ErrorCode::InvalidArgument,
		             "avatar renderer: a triangle names a vertex past the mesh's " +
		                     std::to_string(n));
	if (faceTexcoords.size() != mesh.numVertices())
		return Error(ErrorCode::InvalidArgument,
		             "avatar renderer: " + std::to_string(faceTexcoords.size()) +
		                     " texture coordinates for " +
		                     std::to_string(mesh.numVertices()) + " vertices");
	if (options.width <= 0 || options.height <= 0)
		return Error(ErrorCode::InvalidArgument,
		             "avatar renderer: output size " + std::to_string(options.width) + "x" +
		                     std::to_string(options.height) + " is not positive");
	if (!(options.fovYDegrees > 1.0f && options.fovYDegrees < 170.0f) ||
	    !(options.framing > 0.0f) || options.samples < 1 || options.textureMargin < 0 ||
	    glm::length(options.lightDirection) <= 0.0f)
		return Error(ErrorCode::InvalidArgument,
		             "avatar renderer: field of view outside (1, 170) degrees, framing "
		             "not positive, samples below 1, a negative texture margin or "
		             "no light direction");
	if (auto s = context.makeCurrent(); !s)
		return s.error();

	std::unique_ptr<AvatarRenderer> r(new AvatarRenderer(context));
	r->options_ = options;
	if (auto s = r->setUp(mesh, faceTexcoords, faceMask); !s)
		return s.error();
	TH_LOG(AvatarRenderer, Info)
	        << options.width << "x" << options.height << ", " << mesh.numVertices()
	        << " vertices, " << mesh.numTriangles() << " triangles, " << r->samples_
	        << " samples, on " << context.glRenderer();
	return r;
}

Status AvatarRenderer::setUp(const AvatarMesh &mesh, const std::vector<glm::vec2> &faceTexcoords,
                             const cv::Mat &faceMask)
{
	const int width = options_.width, height = options_.height;
	GLint maxRenderbuffer = 0, maxSamples = 0;
	glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxRenderbuffer);
	glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
	if (width > maxRenderbuffer || height > maxRenderbuffer)
		return Error(ErrorCode::Unsupported,
		             "avatar renderer: output size " + std::to_string(width) + "x" +
		                     std::to_string(height) + " exceeds GL_MAX_RENDERBUFFER_SIZE " +
		                     std::to_string(maxRenderbuffer));
	// Multisampling is a quality setting: ask for more than there is and get
	// the most there is.
	samples_ = std::min(options_.samples, std::max(1, static_cast<int>(maxSamples)));
	if (samples_ != options_.samples)
		TH_LOG(AvatarRenderer, Warning)
		        << options_.samples << " samples asked for, " << samples_ << " available";

	auto texture = FaceTexture::create(faceMask, options_.textureMargin);
	if (!texture)
		return texture.error().withContext("avatar renderer");
	texture_ = std::move(*texture);

	numVertices_ = mesh.numVertices();
	numIndices_ = mesh.indices.size();
	camera_ = frameCamera(mesh, width, height, options_.fovYDegrees, options_.framing,
	                      options_.closeUp);

	restNormals_ =
	        mesh.normals.size() == numVertices_ ? mesh.normals : computeVertexNormals(mesh);
	if (options_.recomputeNormals) {
		indices_ = mesh.indices;
		face_ = mesh.face;
		normalScratch_.resize(numVertices_);
		normals_ = restNormals_;
	}
	const std::vector<glm::vec2> uv = seamTexcoords(mesh, faceTexcoords);
	std::vector<StaticVertex> attributes(numVertices_);
	for (size_t v = 0; v < numVertices_; ++v) {
		const glm::vec4 c = mesh.colours.size() == numVertices_
		                            ? mesh.colours[v]
		                            : glm::vec4(0.6f, 0.6f, 0.6f, 1.0f);
		attributes[v] = { { c.r, c.g, c.b, c.a },
			          { uv[v].x, uv[v].y },
			          mesh.face[v] ? 1.0f : 0.0f };
	}

	glGetError();
	if (Status s = compileProgram(); !s)
		return s;

	// Geometry: positions change every frame (one buffer, allocated once,
	// GL_DYNAMIC_DRAW), and so do normals when they are recomputed; the rest
	// never changes.
	vertexArray_ = makeGlVertexArray();
	positionBuffer_ = makeGlBuffer();
	normalBuffer_ = makeGlBuffer();
	attributeBuffer_ = makeGlBuffer();
	indexBuffer_ = makeGlBuffer();
	glBindVertexArray(vertexArray_.get());
	const auto vec3Bytes = static_cast<GLsizeiptr>(numVertices_ * sizeof(glm::vec3));
	glBindBuffer(GL_ARRAY_BUFFER, positionBuffer_.get());
	glBufferData(GL_ARRAY_BUFFER, vec3Bytes, mesh.positions.data(), GL_DYNAMIC_DRAW);
	glVertexAttribPointer(aPosition, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
	glEnableVertexAttribArray(aPosition);
	glBindBuffer(GL_ARRAY_BUFFER, normalBuffer_.get());
	glBufferData(GL_ARRAY_BUFFER, vec3Bytes, restNormals_.data(),
	             options_.recomputeNormals ? GL_DYNAMIC_DRAW : GL_STATIC_DRAW);
	glVertexAttribPointer(aNormal, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
	glEnableVertexAttribArray(aNormal);
	glBindBuffer(GL_ARRAY_BUFFER, attributeBuffer_.get());
	glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(numVertices_ * sizeof(StaticVertex)),
	             attributes.data(), GL_STATIC_DRAW);
	const auto stride = static_cast<GLsizei>(sizeof(StaticVertex));
	// Byte offsets into the bound buffer are passed as pointers (the GL API).
	auto offset = [](size_t bytes) { return reinterpret_cast<const void *>(bytes); };
	glVertexAttribPointer(aColour, 4, GL_FLOAT, GL_FALSE, stride,
	                      offset(offsetof(StaticVertex, colour)));
	glVertexAttribPointer(aTexcoord, 2, GL_FLOAT, GL_FALSE, stride,
	                      offset(offsetof(StaticVertex, texcoord)));
	glVertexAttribPointer(aFace, 1, GL_FLOAT, GL_FALSE, stride,
	                      offset(offsetof(StaticVertex, face)));
	for (GLuint a : { aColour, aTexcoord, aFace })
		glEnableVertexAttribArray(a);
	glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indexBuffer_.get());
	glBufferData(GL_ELEMENT_ARRAY_BUFFER,
	             static_cast<GLsizeiptr>(numIndices_ * sizeof(uint32_t)), mesh.indices.data(),
	             GL_STATIC_DRAW);
	glBindVertexArray(0);
	glBindBuffer(GL_ARRAY_BUFFER, 0);

	if (Status s = makeFramebuffers(); !s)
		return s;
	if (const GLenum e = glGetError(); e != GL_NO_ERROR)
		return Error(ErrorCode::Device,
		             "avatar renderer: setting up failed: " + glErrorText(e));
	readBack_.create(height, width, CV_8UC4);
	return {};
}

Status AvatarRenderer::compileProgram()
{
	Result<GlShader> vs = compile(GL_VERTEX_SHADER, vertexShader);
	if (!vs)
		return vs.error();
	Result<GlShader> fs = compile(GL_FRAGMENT_SHADER, fragmentShader);
	if (!fs)
		return fs.error();
	program_ = GlProgram(glCreateProgram());
	const GLuint program = program_.get();
	glAttachShader(program, vs->get());
	glAttachShader(program, fs->get());
	glLinkProgram(program);
	GLint linked = 0;
	glGetProgramiv(program, GL_LINK_STATUS, &linked);
	if (!linked) {
		char log[1024] = {};
		glGetProgramInfoLog(program, sizeof(log), nullptr, log);
		return Error(ErrorCode::Device,
		             std::string("avatar renderer: linking the shaders failed: ") + log);
	}
	uModel_ = glGetUniformLocation(program, "uModel");
	uProjection_ = glGetUniformLocation(program, "uProjection");
	uNormalMatrix_ = glGetUniformLocation(program, "uNormalMatrix");
	uLight_ = glGetUniformLocation(program, "uLight");
	uAmbient_ = glGetUniformLocation(program, "uAmbient");
	uFaceLighting_ = glGetUniformLocation(program, "uFaceLighting");
	uTexture_ = glGetUniformLocation(program, "uTexture");
	return {};
}

Status AvatarRenderer::makeFramebuffers()
{
	// The one drawn into (multisampled or not) and, with multisampling, a
	// single-sampled one to resolve into and read back from.
	const int width = options_.width, height = options_.height;
	auto framebuffer = [&](GlFramebuffer &fb, GlRenderbuffer &colour, GlRenderbuffer *depth,
	                       int samples) -> Status {
		const GLsizei storageSamples = samples > 1 ? samples : 0;
		fb = makeGlFramebuffer();
		glBindFramebuffer(GL_FRAMEBUFFER, fb.get());
		colour = makeGlRenderbuffer();
		glBindRenderbuffer(GL_RENDERBUFFER, colour.get());
		glRenderbufferStorageMultisample(GL_RENDERBUFFER, storageSamples, GL_RGBA8, width,
		                                 height);
		glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
		                          colour.get());
		if (depth) {
			*depth = makeGlRenderbuffer();
			glBindRenderbuffer(GL_RENDERBUFFER, depth->get());
			glRenderbufferStorageMultisample(GL_RENDERBUFFER, storageSamples,
			                                 GL_DEPTH_COMPONENT24, width, height);
			glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT,
			                          GL_RENDERBUFFER, depth->get());
		}
		const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
		if (status != GL_FRAMEBUFFER_COMPLETE)
			return Error(ErrorCode::Device,
			             "avatar renderer: the " + std::to_string(width) + "x" +
			                     std::to_string(height) + " framebuffer (" +
			                     std::to_string(samples) +
			                     " samples) is incomplete: status " +
			                     std::to_string(status));
		return {};
	};
	if (Status s = framebuffer(framebuffer_, colourBuffer_, &depthBuffer_, samples_); !s)
		return s;
	if (samples_ > 1)
		if (Status s = framebuffer(resolveFramebuffer_, resolveBuffer_, nullptr, 1); !s)
			return s;
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	glBindRenderbuffer(GL_RENDERBUFFER, 0);
	return {};
}

AvatarRenderer::~AvatarRenderer()
{
	// GL objects belong to the context: it has to be current while the
	// members free them. Should that fail, their deletes go to no context,
	// which EGL's dispatch ignores, and the context's destruction frees them.
	(void)context_.makeCurrent();
}

glm::vec3 AvatarRenderer::project(const glm::vec3 &meshPoint, const glm::mat4 &pose) const
{
	return camera_.project(meshPoint, pose, options_.width, options_.height);
}

Status AvatarRenderer::render(const float *positions, const cv::Mat &shapeNormalisedImage,
                              const glm::mat4 &pose, cv::Mat &outBgr)
{
	if (!positions)
		return Error(ErrorCode::InvalidArgument, "avatar renderer: no vertex positions");
	if (auto s = context_.makeCurrent(); !s)
		return s;
	if (auto s = texture_->update(shapeNormalisedImage); !s)
		return s.error().withContext("avatar renderer");

	const int width = options_.width, height = options_.height;
	const auto vec3Bytes = static_cast<GLsizeiptr>(numVertices_ * 3 * sizeof(float));
	glBindBuffer(GL_ARRAY_BUFFER, positionBuffer_.get());
	glBufferSubData(GL_ARRAY_BUFFER, 0, vec3Bytes, positions);
	if (options_.recomputeNormals) {
		// The deformed face's normals; the rest keep theirs (a file's normals
		// may carry creases that recomputing would smooth away).
		computeVertexNormals(positions, numVertices_, indices_.data(), indices_.size(),
		                     &normalScratch_.data()->x);
		for (size_t v = 0; v < numVertices_; ++v)
			if (face_[v])
				normals_[v] = normalScratch_[v];
		glBindBuffer(GL_ARRAY_BUFFER, normalBuffer_.get());
		glBufferSubData(GL_ARRAY_BUFFER, 0, vec3Bytes, normals_.data());
	}
	glBindBuffer(GL_ARRAY_BUFFER, 0);

	glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.get());
	glViewport(0, 0, width, height);
	glClearColor(options_.background.r, options_.background.g, options_.background.b, 1.0f);
	glClearDepthf(1.0f);
	glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
	glEnable(GL_DEPTH_TEST);
	glDepthFunc(GL_LESS);
	if (options_.cullBackFaces) {
		glEnable(GL_CULL_FACE);
		glCullFace(GL_BACK);
		// Counter-clockwise triangles face out; the projection's flip turns
		// them clockwise on the screen.
		glFrontFace(GL_CW);
	} else {
		glDisable(GL_CULL_FACE);
	}
	glDisable(GL_BLEND);

	const glm::mat4 m = camera_.model(pose);
	const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(m)));
	const glm::vec3 light = glm::normalize(options_.lightDirection);
	glUseProgram(program_.get());
	glUniformMatrix4fv(uModel_, 1, GL_FALSE, glm::value_ptr(m));
	glUniformMatrix4fv(uProjection_, 1, GL_FALSE, glm::value_ptr(camera_.projection));
	glUniformMatrix3fv(uNormalMatrix_, 1, GL_FALSE, glm::value_ptr(normalMatrix));
	glUniform3f(uLight_, light.x, light.y, light.z);
	glUniform1f(uAmbient_, options_.ambient);
	glUniform1f(uFaceLighting_, options_.faceLighting);
	glActiveTexture(GL_TEXTURE0);
	glBindTexture(GL_TEXTURE_2D, texture_->texture());
	glUniform1i(uTexture_, 0);
	glBindVertexArray(vertexArray_.get());
	glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(numIndices_), GL_UNSIGNED_INT, nullptr);
	glBindVertexArray(0);

	if (resolveFramebuffer_) {
		glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_.get());
		glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFramebuffer_.get());
		glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT,
		                  GL_NEAREST);
		glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFramebuffer_.get());
	}
	glPixelStorei(GL_PACK_ALIGNMENT, 4);
	glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, readBack_.data);
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	if (const GLenum e = glGetError(); e != GL_NO_ERROR)
		return Error(ErrorCode::Device,
		             "avatar renderer: drawing failed: " + glErrorText(e));

	// One pass, no allocation once outBgr has the size (cvtColor reuses it).
	outBgr.create(height, width, CV_8UC3);
	cv::cvtColor(readBack_, outBgr, cv::COLOR_RGBA2BGR);
	return {};
}

} // namespace th
