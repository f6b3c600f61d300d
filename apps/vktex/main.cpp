// vktex: one binary, one subcommand per job (see commands.h).
#include <dlfcn.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// Transparent huge pages for the heap. Every buffer of a megabyte or more is
// mmapped (see main) and first touched page by page: on the project's VMs a
// 4 KiB page fault costs more than the work done in the page, and the
// 175k-face sceaux job spent 2.7 s of system time in them. glibc's
// glibc.malloc.hugetlb=1 tunable advises huge pages for those mappings
// (MADV_HUGEPAGE), for the engine's buffers and the Vulkan driver's alike:
// 13.4-14.5 s -> 10.6-11.1 s wall, 2.7 -> 1.0 s system time, +4 MB peak.
// Tunables are read only at start-up, so the process runs itself again with
// it set, once, before anything else happens. A GLIBC_TUNABLES that already
// names glibc.malloc.hugetlb (=0 turns it off) is left as it is; where exec
// fails the job simply runs without.
void restartWithHugePageHeap(char** argv) {
#if defined(__linux__) && defined(__GLIBC__)
    constexpr const char* kTunable = "glibc.malloc.hugetlb";
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables && std::strstr(tunables, kTunable)) return;
    const std::string value = (tunables && *tunables ? std::string(tunables) + ":" : std::string()) + kTunable + "=1";
    if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
    execv("/proc/self/exe", argv);  // returns only on failure
#else
    (void)argv;
#endif
}

// What --version says of the heap: whether huge pages are advised.
std::string heapPagesLine() {
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    const std::string value = tunables ? tunables : "";
    const bool huge = value.find("glibc.malloc.hugetlb=1") != std::string::npos ||
                      value.find("glibc.malloc.hugetlb=2") != std::string::npos;
    return std::string("heap: ") + (huge ? "transparent huge pages" : "4 KiB pages") + " (GLIBC_TUNABLES " +
           (tunables ? "'" + value + "'" : "unset") + ")";
}
}  // namespace

int main(int argc, char** argv) {
    restartWithHugePageHeap(argv);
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
            std::printf("vktex %s\n%s\n%s\n", VKTEX_VERSION, describeDefaultDevice().c_str(), heapPagesLine().c_str());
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
