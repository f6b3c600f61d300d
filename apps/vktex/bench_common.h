// What the benchmarks share: medians, the repeatable --scene/--mesh pairs, and
// the default scenes beside the repository (../shared/scenes).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "commands.h"

namespace vktex::cli {

double median(std::vector<double> values);

using ScenePairs = std::vector<std::pair<std::string, std::string>>;  // (scene dir, mesh file)

// The --scene DIR --mesh FILE pairs of argv, in order. UsageError when a
// --mesh has no --scene before it or a --scene has no --mesh.
ScenePairs takeScenePairs(const ArgList& argv, const std::string& command);
// argv without those pairs (for Args::parse).
ArgList withoutScenePairs(const ArgList& argv);
// The given (scene, mesh) names under ../shared/scenes that exist; Error if none.
ScenePairs defaultScenes(const std::vector<std::pair<const char*, const char*>>& names);

// The options every benchmark takes: --scene/--mesh (repeatable), --repeat, --out.
std::vector<Option> benchOptions();

// Parses a benchmark's arguments into `args` (built with benchOptions()):
// the scene pairs (or `defaults` when none is given) and --repeat (>= 1).
// Returns false when --help was asked for (the help is printed).
struct BenchRun {
    ScenePairs scenes;
    int repeats = 3;
};
bool parseBench(Args& args, const ArgList& argv, const std::string& command,
                const std::vector<std::pair<const char*, const char*>>& defaults, BenchRun& run);

}  // namespace vktex::cli
