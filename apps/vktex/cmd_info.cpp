// vktex info: what a scene holds, before any GPU work — the first thing to run
// on new data to see that mesh, cameras and photos belong together.
#include <cstdio>
#include <filesystem>

#include "cli.h"
#include "commands.h"
#include "scene/camera.h"
#include "scene/frustum.h"
#include "scene/mesh.h"
#include "scene/scene.h"

namespace vktex::cli {

int runInfo(const ArgList& argv) {
    Args args("info", "--scene DIR --mesh FILE [--images DIR]",
              "Summarises the mesh (faces, vertices, bounding box), the cameras and their models, which\n"
              "photos were found, their sizes, and how many faces lie in each photo's view frustum\n"
              "(centroid in front of the camera and projecting inside the image; occlusion ignored).",
              {{"scene", "DIR", "COLMAP scene: DIR/sparse/, DIR/sparse/0/ or DIR/ holds the model"},
               {"mesh", "FILE", "mesh to texture: .ply, .obj, .gltf or .glb"},
               {"images", "DIR", "photo folder (default: DIR/images)"}});
    args.parse(argv);
    if (args.flag("help")) {
        std::fputs(args.help().c_str(), stdout);
        return kExitOk;
    }
    args.applyLogLevel();
    const std::filesystem::path scene_dir = args.required("scene");
    const std::filesystem::path mesh_path = args.required("mesh");

    MeshLoadReport report;
    const Mesh mesh = loadMesh(mesh_path, &report);
    SceneOptions options{scene_dir, std::nullopt, std::nullopt};
    if (auto images = args.value("images")) options.images_dir = *images;
    const Scene scene = loadScene(options);

    const Bounds box = bounds(mesh);
    std::printf("mesh %s\n", mesh_path.string().c_str());
    std::printf("  faces      %zu (read %zu; dropped %zu degenerate, %zu with bad indices; %zu polygons triangulated)\n",
                mesh.faces.size(), report.input_faces, report.degenerate_dropped, report.bad_index_dropped,
                report.polygons_triangulated);
    std::printf("  vertices   %zu\n", mesh.positions.size());
    std::printf("  bounds     min (%.4f, %.4f, %.4f)  max (%.4f, %.4f, %.4f)  size (%.4f, %.4f, %.4f)\n",
                box.min.x, box.min.y, box.min.z, box.max.x, box.max.y, box.max.z, box.max.x - box.min.x,
                box.max.y - box.min.y, box.max.z - box.min.z);

    std::printf("scene %s\n", scene_dir.string().c_str());
    std::printf("  model      %s\n", scene.sparse_dir.string().c_str());
    std::printf("  images     %s\n", scene.images_dir.string().c_str());
    std::printf("  cameras    %zu\n", scene.model.cameras.size());
    for (const Camera& c : scene.model.cameras) {
        std::printf("    camera %u  %s %dx%d  params", c.id, cameraModelName(c.model), c.width, c.height);
        for (double p : c.params) std::printf(" %.6g", p);
        std::printf("\n");
    }
    std::printf("  photos     %zu found, %zu missing (of %zu in the model)\n", scene.photosFound(),
                scene.photosMissing(), scene.photos.size());
    std::printf("    %-24s %-11s %-7s %s\n", "name", "size", "camera", "faces in frustum");
    for (const ScenePhoto& p : scene.photos) {
        const ColmapImage& image = scene.model.images[p.image_index];
        const Camera& camera = scene.model.cameraOf(image);
        const size_t in_frustum = countFacesInFrustum(mesh, camera, image.pose);
        char size[32];
        if (p.found)
            std::snprintf(size, sizeof size, "%dx%d", p.width, p.height);
        else
            std::snprintf(size, sizeof size, "missing");
        std::printf("    %-24s %-11s %-7u %zu\n", image.name.c_str(), size, camera.id, in_frustum);
    }
    return kExitOk;
}

}  // namespace vktex::cli
