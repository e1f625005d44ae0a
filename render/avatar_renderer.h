#pragma once

// The 2.5D avatar of Section 5.1 drawn offscreen with OpenGL ES 3: the mesh,
// deformed per frame (Eqs. 4-5, RbfDeformer), is posed, its face vertices
// sample the frame's shape-normalised image (the dynamic texture map,
// FaceTexture) and the rest keep their static material; the picture is read
// back as BGR for encoding.
//
// Lighting: one directional light plus ambient. It lights the static material
// fully but the face only lightly (RenderOptions::faceLighting), because the
// appearance image already carries the real shading of the face.
//
// Normals: by default the rest pose's, rotated by the pose. The face's
// deformation is in-plane (the shape model has no depth) and its shading comes
// from the texture, so recomputing its normals per frame changes the picture by
// a fraction of faceLighting (0.2) at the cost of a pass over the mesh and an
// upload; RenderOptions::recomputeNormals does it for a more strongly lit face.
// The static parts never deform, so their rest normals are exact.
//
// The camera and the poses are plain geometry (render/avatar_camera.h), the
// seam's texture coordinates too (render/seam_texcoords.h); this class owns
// the GL objects (render/gl_objects.h) and draws. RGBA to BGR is one cvtColor
// into the caller's buffer.

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "platform/error.h"
#include "render/avatar_camera.h"
#include "render/avatar_mesh.h"
#include "render/egl_context.h"
#include "render/face_texture.h"
#include "render/gl_objects.h"
#include "tracking/similarity_transform.h"

namespace th {

struct RenderOptions {
	int width = 640; // output pixels, 1..GL_MAX_RENDERBUFFER_SIZE
	int height = 480;
	glm::vec3 background{ 0.18f, 0.2f, 0.24f }; // RGB in [0, 1]
	float fovYDegrees = 25.0f;                  // vertical field of view, (1, 170)
	// The rest bounding box's front fits the picture with this margin (1: it
	// touches the edges in its tighter direction).
	float framing = 1.1f;
	// The camera frames the face vertices' bounding box instead of the whole
	// mesh's (a close-up of the talking face).
	bool closeUp = false;
	// Multisampling (1: off). llvmpipe supports 4, but at two to three times
	// the cost of a frame (bench/render_bench.cpp), so it is off by default.
	int samples = 1;
	// Skip triangles facing away (counter-clockwise ones face out, as glTF
	// has it). Halves the work for a closed head; a mesh wound inconsistently
	// needs false (lighting is two-sided either way).
	bool cullBackFaces = true;
	// Direction towards the light, in view space (x right, y up, z to the camera).
	glm::vec3 lightDirection{ -0.35f, 0.45f, 0.82f };
	float ambient = 0.35f; // of the static material's colour
	// How much of the lighting the face texture takes: 0 unlit, 1 as the rest.
	float faceLighting = 0.2f;
	// Pixels outside the face mask filled from the face (FaceTexture).
	int textureMargin = 8;
	// Recompute the face's normals from each frame's deformed positions.
	bool recomputeNormals = false;
};

class AvatarRenderer
{
public:
	// `faceTexcoords`: one per vertex, in texture space: (0, 0) the top left
	// corner of the shape-normalised image's first row, (1, 1) the bottom right
	// corner of its last (AvatarBinding::texCoords()); used for face vertices
	// (the others that share a triangle with the face take the mean of their
	// face neighbours', so the seam samples the face's edge). `faceMask`: CV_8UC1, the
	// reference frame's face region (PiecewiseAffineWarp::mask()); its size is the texture's.
	// The mesh must be consistent (per-vertex arrays, indices; AvatarMesh::validate() checks
	// more, the correspondence the renderer does not need). Makes `context` current; the
	// renderer borrows it and must be destroyed before it. Errors: InvalidArgument for an
	// invalid mesh, a texcoord count that is not the vertex count, a bad mask or options;
	// Unsupported for a size or sample count this GL cannot do; Device when GL fails (shader,
	// framebuffer).
	static Result<std::unique_ptr<AvatarRenderer>>
	create(EglContext &context, const AvatarMesh &mesh,
	       const std::vector<glm::vec2> &faceTexcoords, const cv::Mat &faceMask,
	       const RenderOptions &options = {});
	~AvatarRenderer();

	AvatarRenderer(const AvatarRenderer &) = delete;
	AvatarRenderer &operator=(const AvatarRenderer &) = delete;

	// One frame. `positions`: 3 x numVertices floats (x, y, z per vertex, mesh
	// units), the deformed mesh (the non-face vertices at rest).
	// `shapeNormalisedImage`: CV_8UC3 BGR of the mask's size. `pose`: rotation
	// and translation (mesh units) applied about the centre of the mesh's rest
	// bounding box (poseMatrix()). `outBgr` becomes CV_8UC3 height x width; it
	// is reused when it already is (no allocation per frame).
	// Errors: InvalidArgument for a null positions pointer or an image of another
	// size or type; Device when the context cannot be made current.
	Status render(const float *positions, const cv::Mat &shapeNormalisedImage,
	              const glm::mat4 &pose, cv::Mat &outBgr);

	// Where a point of the mesh (mesh units, before pose) lands in the output
	// under `pose`: pixels, x right, y down (pixel centres at integers), and z
	// the depth in [0, 1].
	glm::vec3 project(const glm::vec3 &meshPoint, const glm::mat4 &pose) const;

	const RenderOptions &options() const { return options_; }
	const std::string &glRenderer() const { return context_.glRenderer(); }
	// Samples in use (1 without multisampling).
	int samples() const { return samples_; }
	glm::vec3 centre() const { return camera_.centre; }

private:
	explicit AvatarRenderer(EglContext &context) : context_(context) {}
	Status setUp(const AvatarMesh &mesh, const std::vector<glm::vec2> &faceTexcoords,
	             const cv::Mat &faceMask);
	Status compileProgram();
	Status makeFramebuffers();

	EglContext &context_;
	RenderOptions options_;
	size_t numVertices_ = 0;
	size_t numIndices_ = 0;
	int samples_ = 1;
	CameraFraming camera_;
	cv::Mat readBack_; // RGBA, rows top first
	std::vector<glm::vec3> restNormals_;
	// With recomputeNormals: the triangles, face flags and per-frame normals.
	std::vector<uint32_t> indices_;
	std::vector<uint8_t> face_;
	std::vector<glm::vec3> normals_;
	std::vector<glm::vec3> normalScratch_;

	// GL objects, destroyed (in reverse order) while the destructor has the
	// context current.
	std::unique_ptr<FaceTexture> texture_;
	GlProgram program_;
	GlVertexArray vertexArray_;
	GlBuffer positionBuffer_;
	GlBuffer normalBuffer_;
	GlBuffer attributeBuffer_;
	GlBuffer indexBuffer_;
	GlFramebuffer framebuffer_; // drawn into (multisampled when samples_ > 1)
	GlRenderbuffer colourBuffer_;
	GlRenderbuffer depthBuffer_;
	GlFramebuffer resolveFramebuffer_; // single-sampled, read back
	GlRenderbuffer resolveBuffer_;
	int uModel_ = -1;
	int uProjection_ = -1;
	int uNormalMatrix_ = -1;
	int uLight_ = -1;
	int uAmbient_ = -1;
	int uFaceLighting_ = -1;
	int uTexture_ = -1;
};

} // namespace th
