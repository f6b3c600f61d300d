// vktex bench texture: the whole texturing job per scene, --repeat times, each
// run in a child process (`vktex texture ... --report`), so every run starts
// cold like a user's and its peak memory is its own (wait4's ru_maxrss).
// Prints per-stage and total wall-time medians and the peak memory.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "bench_common.h"
#include "cli.h"
#include "commands.h"
#include "core/error.h"
#include "output/atomic_file.h"

extern char** environ;

namespace vktex::cli {
namespace {

struct RunResult {
    double wall_ms = 0, peak_mb = 0;
    std::vector<std::pair<std::string, double>> stages;  // from the report, in order
};

// The stage times of a report written by textureReportJson: the entries of
// "stages" are objects with "name" then "wall_ms" (and "overlapped": true for
// a stage that ran beside the next ones; its name gets " (overlapped)").
std::vector<std::pair<std::string, double>> readStages(const std::filesystem::path& report) {
    std::ifstream in(report);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    std::vector<std::pair<std::string, double>> out;
    const size_t stages = text.find("\"stages\"");
    if (stages == std::string::npos) throw Error(cat(report.string(), ": no \"stages\" in the report"));
    size_t pos = stages;
    const size_t end = text.find(']', stages);
    while (true) {
        const size_t name = text.find("\"name\": \"", pos);
        if (name == std::string::npos || name > end) break;
        const size_t name_end = text.find('"', name + 9);
        const size_t wall = text.find("\"wall_ms\": ", name_end);
        if (name_end == std::string::npos || wall == std::string::npos) break;
        const size_t entry_end = std::min(text.find('}', wall), end);
        const size_t overlapped = text.find("\"overlapped\": true", wall);
        const bool beside = overlapped != std::string::npos && overlapped < entry_end;
        out.emplace_back(text.substr(name + 9, name_end - name - 9) + (beside ? " (overlapped)" : ""),
                         std::strtod(text.c_str() + wall + 11, nullptr));
        pos = wall;
    }
    return out;
}

RunResult runChild(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    pid_t pid = 0;
    // The child's stdout (the output path) is not part of the table.
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) throw Error(cat("bench texture: cannot start ", args[0]));
    int status = 0;
    rusage usage{};
    if (wait4(pid, &status, 0, &usage) != pid) throw Error("bench texture: wait4 failed");
    RunResult r;
    r.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw Error(cat("bench texture: `vktex texture` failed (exit status ", WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                        ") on ", args[3]));
    r.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
    return r;
}

}  // namespace

int runBenchTexture(const ArgList& argv) {
    Args args("bench texture", "[--scene DIR --mesh FILE]... [--repeat N] [--out table.md]",
              "Times `vktex texture` per scene (each run a fresh process, output to a temporary folder):\n"
              "medians over --repeat runs of each stage's wall time and of the whole process, and the\n"
              "largest peak resident memory. Without --scene: sceaux with both meshes from ../shared/scenes.",
              benchOptions());
    BenchRun run;
    if (!parseBench(args, argv, "bench texture", {{"sceaux", "scene_mesh.ply"}, {"sceaux", "scene_mesh_refine.ply"}},
                    run))
        return kExitOk;
    const int repeats = run.repeats;
    const ScenePairs& scenes = run.scenes;

    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) throw Error("bench texture: cannot find the vktex executable (/proc/self/exe)");
    self[n] = '\0';
    const std::filesystem::path tmp = std::filesystem::temp_directory_path() / cat("vktex-bench-", getpid());
    std::filesystem::create_directories(tmp);

    std::ostringstream table;
    table << "| scene | mesh | runs | process ms | stages (median wall ms) | peak MB |\n|---|---|---|---|---|---|\n";
    for (const auto& [scene_dir, mesh_path] : scenes) {
        std::vector<double> wall, peak;
        std::map<std::string, std::vector<double>> stage_ms;
        std::vector<std::string> stage_order;
        for (int r = 0; r < repeats; ++r) {
            std::vector<std::string> child{self, "texture", "--scene", scene_dir, "--mesh", mesh_path, "--out",
                                           (tmp / "bench.glb").string(), "--report", (tmp / "report.json").string(),
                                           "--quiet"};
            if (args.flag("validate")) child.push_back("--validate");
            if (auto device = args.value("device")) {
                child.push_back("--device");
                child.push_back(*device);
            }
            const RunResult result = runChild(child);
            wall.push_back(result.wall_ms);
            peak.push_back(result.peak_mb);
            for (const auto& [name, ms] : readStages(tmp / "report.json")) {
                if (!stage_ms.count(name)) stage_order.push_back(name);
                stage_ms[name].push_back(ms);
            }
        }
        std::string stages;
        for (const std::string& name : stage_order) stages += cat(stages.empty() ? "" : ", ", name, " ", static_cast<long>(median(stage_ms[name]) + 0.5));
        char line[1024];
        std::snprintf(line, sizeof line, "| %s | %s | %d | %.0f | %s | %.0f |\n",
                      std::filesystem::path(scene_dir).filename().string().c_str(),
                      std::filesystem::path(mesh_path).filename().string().c_str(), repeats, median(wall),
                      stages.c_str(), *std::max_element(peak.begin(), peak.end()));
        table << line;
        std::fputs(line, stderr);
    }
    std::filesystem::remove_all(tmp);
    std::fputs(table.str().c_str(), stdout);
    if (auto out = args.value("out")) writeFileAtomically(*out, [&](std::ostream& o) { o << table.str(); });
    return kExitOk;
}

}  // namespace vktex::cli
