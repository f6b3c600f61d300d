// Opens libvktex_oiio.so (image/oiio_plugin_api.h) on first use, once per
// process. Looked for, in order: the file named by VKTEX_OIIO_PLUGIN, the
// executable's own folder, and the build tree it was built in.
#pragma once

#include <string>
#include <vector>

#include "image/oiio_plugin_api.h"

namespace vktex {

// The module's functions; throws vktex::Error starting with `what` (a file
// name, say) and saying why it could not be opened, naming every place looked.
const oiio::PluginApi& oiioPlugin(const std::string& what);

// One attempt over `candidates` (module paths, in order), without the
// process-wide caching of oiioPlugin: the module's functions, or null and
// `failure` naming each candidate and why it was not used. For tests.
struct OiioPluginLoad {
    const oiio::PluginApi* api = nullptr;
    std::string failure;
};
OiioPluginLoad loadOiioPlugin(const std::vector<std::string>& candidates);

}  // namespace vktex
