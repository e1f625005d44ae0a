#include "render/avatar_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include <GLES3/gl3.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <opencv2/imgproc.hpp>

#include "platform/log.h"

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

Result<GLuint> compile(GLenum type, const char *source)
{
	const GLuint shader = glCreateShader(type);
	glShaderSource(shader, 1, &source, nullptr);
	glCompileShader(shader);
	GLint ok = 0;
	glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
	if (!ok) {
		char log[1024] = {};
		glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
		glDeleteShader(shader);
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
	        << " samples, on " << context.renderer();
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

	// The camera frames the rest bounding box (or the face's, for a close-up);
	// the pose turns the mesh about the centre of the whole box.
	auto box = [&](bool faceOnly, glm::vec3 &lo, glm::vec3 &hi) {
		lo = glm::vec3(std::numeric_limits<float>::max());
		hi = glm::vec3(-std::numeric_limits<float>::max());
		for (size_t v = 0; v < numVertices_; ++v)
			if (!faceOnly || mesh.face[v]) {
				lo = glm::min(lo, mesh.positions[v]);
				hi = glm::max(hi, mesh.positions[v]);
			}
	};
	glm::vec3 lo, hi;
	box(false, lo, hi);
	centre_ = 0.5f * (lo + hi);
	const float radius = glm::length(0.5f * (hi - lo));
	const bool closeUp = options_.closeUp &&
	                     std::find(mesh.face.begin(), mesh.face.end(), 1) != mesh.face.end();
	if (closeUp)
		box(true, lo, hi);
	const glm::vec3 target = 0.5f * (lo + hi);
	const glm::vec3 half = glm::max(0.5f * (hi - lo), glm::vec3(1e-6f));
	const float aspect = static_cast<float>(width) / static_cast<float>(height);
	const float tanHalf = std::tan(glm::radians(options_.fovYDegrees) * 0.5f);
	const float toFront =
	        options_.framing * std::max(half.y / tanHalf, half.x / (tanHalf * aspect));
	const float distance = toFront + half.z;
	view_ = glm::lookAt(target + glm::vec3(0.0f, 0.0f, distance), target,
	                    glm::vec3(0.0f, 1.0f, 0.0f));
	// Depth range: the whole mesh, turned any way about its centre.
	const float toCentre = glm::length(target + glm::vec3(0.0f, 0.0f, distance) - centre_);
	const float nearPlane = std::max(0.01f * toCentre, toCentre - 2.0f * radius);
	const float farPlane = toCentre + 4.0f * radius;
	// Upside down, so that glReadPixels's bottom-up rows come out top first.
	projection_ =
	        glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, -1.0f, 1.0f)) *
	        glm::perspective(glm::radians(options_.fovYDegrees), aspect, nearPlane, farPlane);

	// Per-vertex static attributes. A vertex that is not face but shares a
	// triangle with face vertices takes their mean texture coordinate, so the
	// seam triangles sample the face's edge rather than wherever its own
	// (unused) coordinate points.
	restNormals_ =
	        mesh.normals.size() == numVertices_ ? mesh.normals : computeVertexNormals(mesh);
	if (options_.recomputeNormals) {
		indices_ = mesh.indices;
		face_ = mesh.face;
		normalScratch_.resize(numVertices_);
		normals_ = restNormals_;
	}
	std::vector<glm::vec2> uv(numVertices_, glm::vec2(0.0f));
	std::vector<int> uvCount(numVertices_, 0);
	for (size_t v = 0; v < numVertices_; ++v)
		if (mesh.face[v])
			uv[v] = faceTexcoords[v];
	for (size_t t = 0; t + 2 < numIndices_; t += 3)
		for (int a = 0; a < 3; ++a) {
			const uint32_t v = mesh.indices[t + static_cast<size_t>(a)];
			if (mesh.face[v])
				continue;
			for (int b = 0; b < 3; ++b) {
				const uint32_t w = mesh.indices[t + static_cast<size_t>(b)];
				if (mesh.face[w]) {
					uv[v] += faceTexcoords[w];
					++uvCount[v];
				}
			}
		}
	std::vector<StaticVertex> attributes(numVertices_);
	for (size_t v = 0; v < numVertices_; ++v) {
		StaticVertex &s = attributes[v];
		const glm::vec4 c = mesh.colours.size() == numVertices_
		                            ? mesh.colours[v]
		                            : glm::vec4(0.6f, 0.6f, 0.6f, 1.0f);
		glm::vec2 t = uv[v];
		if (!mesh.face[v])
			t = uvCount[v] ? t / static_cast<float>(uvCount[v]) : glm::vec2(0.0f);
		s = { { c.r, c.g, c.b, c.a }, { t.x, t.y }, mesh.face[v] ? 1.0f : 0.0f };
	}

	glGetError();
	// Shaders.
	auto vs = compile(GL_VERTEX_SHADER, vertexShader);
	if (!vs)
		return vs.error();
	auto fs = compile(GL_FRAGMENT_SHADER, fragmentShader);
	if (!fs) {
		glDeleteShader(*vs);
		return fs.error();
	}
	program_ = glCreateProgram();
	glAttachShader(program_, *vs);
	glAttachShader(program_, *fs);
	glLinkProgram(program_);
	glDeleteShader(*vs);
	glDeleteShader(*fs);
	GLint linked = 0;
	glGetProgramiv(program_, GL_LINK_STATUS, &linked);
	if (!linked) {
		char log[1024] = {};
		glGetProgramInfoLog(program_, sizeof(log), nullptr, log);
		return Error(ErrorCode::Device,
		             std::string("avatar renderer: linking the shaders failed: ") + log);
	}
	uModel_ = glGetUniformLocation(program_, "uModel");
	uProjection_ = glGetUniformLocation(program_, "uProjection");
	uNormalMatrix_ = glGetUniformLocation(program_, "uNormalMatrix");
	uLight_ = glGetUniformLocation(program_, "uLight");
	uAmbient_ = glGetUniformLocation(program_, "uAmbient");
	uFaceLighting_ = glGetUniformLocation(program_, "uFaceLighting");
	uTexture_ = glGetUniformLocation(program_, "uTexture");

	// Geometry: positions change every frame (one buffer, allocated once,
	// GL_DYNAMIC_DRAW), and so do normals when they are recomputed; the rest
	// never changes.
	GLuint names[4] = {};
	glGenVertexArrays(1, names);
	vertexArray_ = names[0];
	glGenBuffers(4, names);
	positionBuffer_ = names[0];
	normalBuffer_ = names[1];
	attributeBuffer_ = names[2];
	indexBuffer_ = names[3];
	glBindVertexArray(vertexArray_);
	const auto vec3Bytes = static_cast<GLsizeiptr>(numVertices_ * sizeof(glm::vec3));
	glBindBuffer(GL_ARRAY_BUFFER, positionBuffer_);
	glBufferData(GL_ARRAY_BUFFER, vec3Bytes, mesh.positions.data(), GL_DYNAMIC_DRAW);
	glVertexAttribPointer(aPosition, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
	glEnableVertexAttribArray(aPosition);
	glBindBuffer(GL_ARRAY_BUFFER, normalBuffer_);
	glBufferData(GL_ARRAY_BUFFER, vec3Bytes, restNormals_.data(),
	             options_.recomputeNormals ? GL_DYNAMIC_DRAW : GL_STATIC_DRAW);
	glVertexAttribPointer(aNormal, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
	glEnableVertexAttribArray(aNormal);
	glBindBuffer(GL_ARRAY_BUFFER, attributeBuffer_);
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
	glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indexBuffer_);
	glBufferData(GL_ELEMENT_ARRAY_BUFFER,
	             static_cast<GLsizeiptr>(numIndices_ * sizeof(uint32_t)), mesh.indices.data(),
	             GL_STATIC_DRAW);
	glBindVertexArray(0);
	glBindBuffer(GL_ARRAY_BUFFER, 0);

	// Framebuffers: draw (multisampled or not) and, with multisampling, a
	// single-sampled one to resolve into and read back from.
	auto framebuffer = [&](GLuint &fb, GLuint &colour, GLuint *depth, int samples) -> Status {
		glGenFramebuffers(1, &fb);
		glBindFramebuffer(GL_FRAMEBUFFER, fb);
		glGenRenderbuffers(1, &colour);
		glBindRenderbuffer(GL_RENDERBUFFER, colour);
		glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0,
		                                 GL_RGBA8, width, height);
		glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
		                          colour);
		if (depth) {
			glGenRenderbuffers(1, depth);
			glBindRenderbuffer(GL_RENDERBUFFER, *depth);
			glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0,
			                                 GL_DEPTH_COMPONENT24, width, height);
			glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT,
			                          GL_RENDERBUFFER, *depth);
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
	GLuint fb = 0, colour = 0, depth = 0;
	Status s = framebuffer(fb, colour, &depth, samples_);
	framebuffer_ = fb;
	colourBuffer_ = colour;
	depthBuffer_ = depth;
	if (!s)
		return s;
	if (samples_ > 1) {
		GLuint rfb = 0, rcolour = 0;
		s = framebuffer(rfb, rcolour, nullptr, 1);
		resolveFramebuffer_ = rfb;
		resolveBuffer_ = rcolour;
		if (!s)
			return s;
	}
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	glBindRenderbuffer(GL_RENDERBUFFER, 0);
	if (const GLenum e = glGetError(); e != GL_NO_ERROR)
		return Error(ErrorCode::Device,
		             "avatar renderer: setting up failed: " + glErrorText(e));
	readBack_.create(height, width, CV_8UC4);
	return {};
}

AvatarRenderer::~AvatarRenderer()
{
	release();
}

void AvatarRenderer::release()
{
	// GL objects belong to the context: it has to be current to free them.
	if (!context_.makeCurrent())
		return;
	texture_.reset();
	if (program_)
		glDeleteProgram(program_);
	const GLuint vao = vertexArray_;
	if (vao)
		glDeleteVertexArrays(1, &vao);
	const GLuint buffers[] = { positionBuffer_, normalBuffer_, attributeBuffer_, indexBuffer_ };
	glDeleteBuffers(4, buffers); // zero names are ignored
	const GLuint framebuffers[] = { framebuffer_, resolveFramebuffer_ };
	glDeleteFramebuffers(2, framebuffers);
	const GLuint renderbuffers[] = { colourBuffer_, depthBuffer_, resolveBuffer_ };
	glDeleteRenderbuffers(3, renderbuffers);
	program_ = vertexArray_ = 0;
}

glm::mat4 AvatarRenderer::model(const glm::mat4 &pose) const
{
	// Section 5.1: pose is applied to the mesh before rendering, about its centre.
	return view_ * glm::translate(glm::mat4(1.0f), centre_) * pose *
	       glm::translate(glm::mat4(1.0f), -centre_);
}

glm::vec3 AvatarRenderer::project(const glm::vec3 &meshPoint, const glm::mat4 &pose) const
{
	const glm::vec4 clip = projection_ * model(pose) * glm::vec4(meshPoint, 1.0f);
	const glm::vec3 ndc = glm::vec3(clip) / clip.w;
	// The projection's flip makes row 0 the top one, as read back.
	return { (ndc.x * 0.5f + 0.5f) * static_cast<float>(options_.width) - 0.5f,
		 (ndc.y * 0.5f + 0.5f) * static_cast<float>(options_.height) - 0.5f,
		 ndc.z * 0.5f + 0.5f };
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
	glBindBuffer(GL_ARRAY_BUFFER, positionBuffer_);
	glBufferSubData(GL_ARRAY_BUFFER, 0, vec3Bytes, positions);
	if (options_.recomputeNormals) {
		// The deformed face's normals; the rest keep theirs (a file's normals
		// may carry creases that recomputing would smooth away).
		computeVertexNormals(positions, numVertices_, indices_.data(), indices_.size(),
		                     &normalScratch_.data()->x);
		for (size_t v = 0; v < numVertices_; ++v)
			if (face_[v])
				normals_[v] = normalScratch_[v];
		glBindBuffer(GL_ARRAY_BUFFER, normalBuffer_);
		glBufferSubData(GL_ARRAY_BUFFER, 0, vec3Bytes, normals_.data());
	}
	glBindBuffer(GL_ARRAY_BUFFER, 0);

	glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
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

	const glm::mat4 m = model(pose);
	const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(m)));
	const glm::vec3 light = glm::normalize(options_.lightDirection);
	glUseProgram(program_);
	glUniformMatrix4fv(uModel_, 1, GL_FALSE, glm::value_ptr(m));
	glUniformMatrix4fv(uProjection_, 1, GL_FALSE, glm::value_ptr(projection_));
	glUniformMatrix3fv(uNormalMatrix_, 1, GL_FALSE, glm::value_ptr(normalMatrix));
	glUniform3f(uLight_, light.x, light.y, light.z);
	glUniform1f(uAmbient_, options_.ambient);
	glUniform1f(uFaceLighting_, options_.faceLighting);
	glActiveTexture(GL_TEXTURE0);
	glBindTexture(GL_TEXTURE_2D, texture_->texture());
	glUniform1i(uTexture_, 0);
	glBindVertexArray(vertexArray_);
	glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(numIndices_), GL_UNSIGNED_INT, nullptr);
	glBindVertexArray(0);

	if (resolveFramebuffer_) {
		glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
		glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFramebuffer_);
		glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT,
		                  GL_NEAREST);
		glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFramebuffer_);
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

glm::mat4 poseMatrix(double yawDeg, double pitchDeg, double rollDeg, glm::vec3 translation)
{
	const glm::mat4 yaw = glm::rotate(glm::mat4(1.0f), glm::radians(static_cast<float>(yawDeg)),
	                                  glm::vec3(0.0f, 1.0f, 0.0f));
	const glm::mat4 pitch =
	        glm::rotate(glm::mat4(1.0f), glm::radians(static_cast<float>(pitchDeg)),
	                    glm::vec3(1.0f, 0.0f, 0.0f));
	const glm::mat4 roll =
	        glm::rotate(glm::mat4(1.0f), glm::radians(static_cast<float>(rollDeg)),
	                    glm::vec3(0.0f, 0.0f, 1.0f));
	return glm::translate(glm::mat4(1.0f), translation) * yaw * pitch * roll;
}

glm::mat4 poseFromSimilarity(const Similarity &pose, const Similarity &mean,
                             double meshUnitsPerPixel)
{
	const double meanScale = mean.scale();
	const double scale = meanScale > 0 ? pose.scale() / meanScale : 1.0;
	// Image angles turn clockwise on screen (y down); the mesh's roll is
	// counter-clockwise as seen, hence the sign.
	const double roll = -(pose.angle() - mean.angle());
	const glm::vec3 shift(static_cast<float>((pose.tx - mean.tx) * meshUnitsPerPixel),
	                      static_cast<float>(-(pose.ty - mean.ty) * meshUnitsPerPixel), 0.0f);
	return glm::translate(glm::mat4(1.0f), shift) *
	       glm::rotate(glm::mat4(1.0f), static_cast<float>(roll), glm::vec3(0.0f, 0.0f, 1.0f)) *
	       glm::scale(glm::mat4(1.0f), glm::vec3(static_cast<float>(scale)));
}

} // namespace th
