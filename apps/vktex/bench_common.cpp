#include "bench_common.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "cli.h"
#include "core/error.h"

namespace vktex::cli {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

ScenePairs takeScenePairs(const ArgList& argv, const std::string& command) {
    ScenePairs scenes;
    for (size_t i = 0; i + 1 < argv.size(); ++i) {
        if (argv[i] != "--scene" && argv[i] != "--mesh") continue;
        if (argv[i] == "--scene")
            scenes.emplace_back(argv[i + 1], "");
        else if (scenes.empty() || !scenes.back().second.empty())
            throw UsageError(cat("vktex ", command, ": --mesh must follow its --scene"));
        else
            scenes.back().second = argv[i + 1];
        ++i;
    }
    for (const auto& s : scenes)
        if (s.second.empty()) throw UsageError(cat("vktex ", command, ": --scene ", s.first, " has no --mesh"));
    return scenes;
}

ArgList withoutScenePairs(const ArgList& argv) {
    ArgList rest;
    for (size_t i = 0; i < argv.size(); ++i) {
        if ((argv[i] == "--scene" || argv[i] == "--mesh") && i + 1 < argv.size()) {
            ++i;
            continue;
        }
        rest.push_back(argv[i]);
    }
    return rest;
}

ScenePairs defaultScenes(const std::vector<std::pair<const char*, const char*>>& names) {
    const std::filesystem::path shared = std::filesystem::path(VKTEX_SOURCE_DIR) / ".." / "shared" / "scenes";
    ScenePairs scenes;
    for (const auto& [scene, mesh] : names)
        if (std::filesystem::exists(shared / scene / mesh))
            scenes.emplace_back((shared / scene).lexically_normal().string(),
                                (shared / scene / mesh).lexically_normal().string());
    if (scenes.empty()) throw Error(cat("no scenes given and none found in ", shared.string()));
    return scenes;
}

std::vector<Option> benchOptions() {
    return {{"scene", "DIR", "scene folder (repeatable, paired with --mesh in order)"},
            {"mesh", "FILE", "mesh for the preceding --scene"},
            {"repeat", "N", "runs per scene (default 3)"},
            {"out", "FILE", "also write the table here"}};
}

bool parseBench(Args& args, const ArgList& argv, const std::string& command,
                const std::vector<std::pair<const char*, const char*>>& defaults, BenchRun& run) {
    run.scenes = takeScenePairs(argv, command);
    args.parse(withoutScenePairs(argv));
    if (args.flag("help")) {
        std::fputs(args.help().c_str(), stdout);
        return false;
    }
    args.applyLogLevel();
    run.repeats = static_cast<int>(args.number("repeat", 3));
    if (run.repeats < 1) throw UsageError(cat("vktex ", command, ": --repeat must be at least 1"));
    if (run.scenes.empty()) run.scenes = defaultScenes(defaults);
    return true;
}

}  // namespace vktex::cli
