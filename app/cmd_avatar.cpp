// talkinghead avatar: the project's default avatar for a trained model
// (Section 5.1): a dense generic face mesh adapted to the model's mean shape,
// joined to a head, neck and shoulders that are not face, with the landmark
// correspondence and the face tags inside the .glb.

#include <cstdio>
#include <memory>

#include "app/cli.h"
#include "render/avatar_mesh.h"
#include "render/avatar_video.h"
#include "render/face_avatar.h"
#include "tracking/face_model.h"

namespace th::cli {

namespace {

struct AvatarArgs {
	std::string model, out;
	AvatarOptions options;
	bool quiet = false;
};

int runAvatar(const AvatarArgs &args)
{
	if (int rc = refuseOutputsThatAreInputs({ args.out }, { args.model }))
		return rc;
	if (fs::path(args.out).extension() != ".glb")
		return fail("--out " + args.out + ": the avatar is written as binary glTF (.glb)",
		            kExitUsage);
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());
	Result<AvatarMesh> mesh = FaceAvatar::defaultMesh(*model, args.options);
	if (!mesh)
		return fail(mesh.error().withContext(args.model));
	if (Status s = saveAvatarGlb(*mesh, args.out); !s)
		return fail(s.error());
	if (!args.quiet) {
		size_t face = 0;
		for (uint8_t f : mesh->face)
			face += f != 0;
		std::printf("%s: %zu vertices (%zu face, %zu constrained), %zu triangles\n",
		            args.out.c_str(), mesh->numVertices(), face,
		            mesh->landmarkVertex.size(), mesh->numTriangles());
	}
	return kExitOk;
}

} // namespace

void addAvatarCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<AvatarArgs>();
	CLI::App *cmd = addCommand(
	        app, "avatar", "Make the default 3D avatar for a face model (Section 5.1)",
	        "Make the default avatar for a model (Section 5.1): a dense generic face mesh\n"
	        "adapted to the model's mean shape with a plausible depth, joined to a head, neck\n"
	        "and shoulders that are not face. The .glb carries which vertices are face and\n"
	        "which vertex each landmark constrains, so `synth --avatar` and `render` can use\n"
	        "it, and any glTF tool can open it.");
	cmd->add_option("--model", args->model, "The face model")->required();
	cmd->add_option("--out", args->out, "The avatar (.glb)")->required();
	cmd->add_option("--face-vertices", args->options.faceVertices,
	                "About how many vertices the face has")
	        ->capture_default_str()
	        ->check(CLI::Range(200, 200000));
	cmd->add_option("--face-width", args->options.faceWidth, "Face width, mesh units (metres)")
	        ->capture_default_str()
	        ->check(CLI::PositiveNumber);
	cmd->add_flag("-q,--quiet", args->quiet, "No summary on stdout");
	cmd->callback([args, &exitCode] { exitCode = runAvatar(*args); });
}

} // namespace th::cli
