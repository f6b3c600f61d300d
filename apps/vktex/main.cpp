// vktex: one binary, one subcommand per job (see commands.h).
#include <malloc.h>
#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "core/error.h"

namespace {

using namespace vktex::cli;

struct Command {
    const char* name;
    const char* summary;
    int (*run)(const ArgList&);
};

constexpr Command kCommands[] = {
    {"texture", "texture a mesh from the photos: the main job (.glb or .obj out)", runTexture},
    {"render", "render a textured model from a photo's camera; --compare: error against the photo", runRender},
    {"info", "summarise a scene (mesh, cameras, photos) without touching the GPU", runInfo},
    {"visibility", "per-photo visibility images, depth images and per-face statistics", runVisibility},
    {"bench", "benchmarks (vktex bench visibility): timings, never pass/fail", runBench},
    {"devices", "list Vulkan devices and the limits vktex depends on", runDevices},
};

// With --validate, keep the validation layer and lavapipe mapped until exit: the
// loader unloads them at vkDestroyInstance, and a leak checker (the ASan pass of
// CI) could then not name their frames, nor match the suppressions for the
// layer's own leaks (.ci/lsan.supp). The handles are deliberately never closed.
void pinVulkanLibrariesForDiagnostics(const std::vector<std::string>& args) {
    if (std::find(args.begin(), args.end(), "--validate") == args.end()) return;
    for (const char* name : {"libVkLayer_khronos_validation.so", "libvulkan_lvp.so"})
        dlopen(name, RTLD_NOW | RTLD_NODELETE);
}

void printHelp(FILE* out) {
    std::fprintf(out,
                 "vktex %s - textures 3D meshes from calibrated photos on the GPU (Vulkan compute)\n\n"
                 "usage: vktex COMMAND [options]     (vktex COMMAND --help for its options)\n"
                 "       vktex --version | --help\n\ncommands:\n",
                 VKTEX_VERSION);
    for (const Command& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
    std::fprintf(out, "\nexit status: 0 success, 1 runtime or input error, 2 usage error\n");
}

}  // namespace

namespace {
constexpr int kMmapThresholdBytes = 1 << 20;
}  // namespace

int main(int argc, char** argv) {
    // Photos, visibility buffers and atlas pages are tens of MB each and come
    // and go per photo and per stage. glibc raises its mmap threshold after
    // the first such buffer is freed and then keeps later ones in its heaps,
    // so freed memory stayed resident (about 200 MB on the 175k-face Sceaux
    // job). A fixed threshold keeps every large buffer mmapped: freed at once.
    mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) {
        printHelp(stderr);
        return kExitUsage;
    }
    pinVulkanLibrariesForDiagnostics(args);
    const std::string first = args.front();
    if (first == "--help" || first == "-h" || first == "help") {
        printHelp(stdout);
        return kExitOk;
    }
    try {
        if (first == "--version") {
            std::printf("vktex %s\n%s\n", VKTEX_VERSION, describeDefaultDevice().c_str());
            return kExitOk;
        }
        for (const Command& c : kCommands)
            if (first == c.name) return c.run(ArgList(args.begin() + 1, args.end()));
        std::fprintf(stderr, "vktex: unknown command '%s' (see 'vktex --help')\n", first.c_str());
        return kExitUsage;
    } catch (const UsageError& e) {
        std::fprintf(stderr, "%s\n(see 'vktex %s --help')\n", e.what(), first.c_str());
        return kExitUsage;
    } catch (const vktex::Error& e) {
        std::fprintf(stderr, "vktex: error: %s\n", e.what());
        return kExitError;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vktex: internal error: %s\n", e.what());
        return kExitError;
    }
}
