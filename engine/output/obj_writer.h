// Writes a TexturedModel as Wavefront OBJ + MTL + one image per page, for
// MeshLab, Blender and most DCC tools.
//  - `path` = DIR/NAME.obj; alongside it DIR/NAME.mtl and DIR/NAME_page<K>.png
//    (or .jpg when options.format is Jpeg). The OBJ references the MTL with a
//    relative name, the MTL the images likewise.
//  - World frame as is (Z up; OBJ has no convention, Blender's importer can
//    be told), positions written as origin + position in double precision,
//    in fixed point with as many decimals as resolve half the float spacing
//    of the largest relative coordinate (%.17g would be noisy, 9 significant
//    digits too coarse: centimetres at a UTM northing), normals, UVs with v
//    flipped (OBJ's v grows upwards): vt u (1 - v).
//  - `path` must end in .obj (case-insensitive).
//  - One material per page (map_Kd), faces grouped by page (usemtl).
// Atomic per file: images, then MTL, then the OBJ last, each through a
// temporary file and rename, so a complete OBJ means its companions are
// complete. On failure, the files this call created are removed again.
// Throws vktex::Error naming the file on failure or an invalid model
// (validateTexturedModel).
#pragma once

#include <filesystem>

#include "output/gltf_writer.h"
#include "scene/textured_model.h"

namespace vktex {

void writeObj(const std::filesystem::path& path, const TexturedModel& model, const ModelWriteOptions& options = {});

}  // namespace vktex
