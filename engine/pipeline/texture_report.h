// The texturing report: JSON for scripts (--report FILE) and a short summary
// for people (stderr).
#pragma once

#include <filesystem>
#include <string>

#include "pipeline/texture_job.h"

namespace vktex {

std::string textureReportJson(const TextureJobReport& report);
// Written atomically (temporary file + rename).
void writeTextureReport(const std::filesystem::path& path, const TextureJobReport& report);
// A few lines: faces textured / partial / untextured, charts, pages, stage times, memory.
std::string textureReportSummary(const TextureJobReport& report);

}  // namespace vktex
