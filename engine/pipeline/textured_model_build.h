// Assembling the output model from the mesh and its atlas: a vertex per
// (mesh vertex, chart) — a vertex on a chart border appears once per chart,
// with that chart's UV — and per (mesh vertex, flat block) for faces no photo
// sees; one primitive per page, faces in mesh order; normals area-weighted per
// output vertex from its faces, each face's normal turned towards the camera
// it is textured from (inconsistent winding must not flip shading).
#pragma once

#include <vector>

#include "atlas/atlas_raster.h"
#include "atlas/chart_packing.h"
#include "atlas/charts.h"
#include "scene/mesh.h"
#include "scene/textured_model.h"

namespace vktex {

// `views` per photo index (for the normal orientation). Pages are moved in.
TexturedModel buildTexturedModel(const Mesh& mesh, const ChartSet& charts, const AtlasLayout& layout,
                                 const AtlasRaster& raster, const std::vector<ViewProjection>& views,
                                 std::vector<RgbImage> pages);

}  // namespace vktex
