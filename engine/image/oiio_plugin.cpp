#include "image/oiio_plugin.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

#include "core/error.h"

namespace vktex {
namespace {

constexpr const char* kModuleName = "libvktex_oiio.so";

std::filesystem::path executableFolder() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::filesystem::path() : exe.parent_path();
}

std::vector<std::string> defaultCandidates() {
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("VKTEX_OIIO_PLUGIN"); env && *env) candidates.emplace_back(env);
    if (const std::filesystem::path dir = executableFolder(); !dir.empty())
        candidates.push_back((dir / kModuleName).string());
#ifdef VKTEX_OIIO_PLUGIN_BUILD_PATH
    candidates.emplace_back(VKTEX_OIIO_PLUGIN_BUILD_PATH);
#endif
    return candidates;
}

}  // namespace

OiioPluginLoad loadOiioPlugin(const std::vector<std::string>& candidates) {
    OiioPluginLoad result;
    std::string tried;
    for (const std::string& path : candidates) {
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) {
            tried += cat(tried.empty() ? "" : "; ", path, ": not found");
            continue;
        }
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            const char* why = dlerror();
            tried += cat(tried.empty() ? "" : "; ", path, ": ", why ? why : "dlopen failed");
            continue;
        }
        using Entry = const oiio::PluginApi* (*)();
        auto entry = reinterpret_cast<Entry>(dlsym(handle, kVktexOiioPluginSymbol));
        const oiio::PluginApi* api = entry ? entry() : nullptr;
        if (!api || api->version != oiio::kPluginApiVersion) {
            tried += cat(tried.empty() ? "" : "; ", path, ": not a vktex OpenImageIO module of interface version ",
                         oiio::kPluginApiVersion);
            dlclose(handle);
            continue;
        }
        result.api = api;  // kept open for the life of the process
        return result;
    }
    result.failure = cat("the OpenImageIO module (", kModuleName, ") that handles formats other than PNG and 8-bit ",
                         "JPEG could not be opened (", tried.empty() ? "nowhere to look" : tried, ")");
    return result;
}

const oiio::PluginApi& oiioPlugin(const std::string& what) {
    static std::once_flag once;
    static OiioPluginLoad loaded;
    std::call_once(once, [] { loaded = loadOiioPlugin(defaultCandidates()); });
    if (!loaded.api) throw Error(cat(what, ": ", loaded.failure));
    return *loaded.api;
}

}  // namespace vktex
