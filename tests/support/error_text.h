// The message of the vktex::Error a call throws, or "no error": tests compare
// error texts exactly.
#pragma once

#include <functional>
#include <string>

#include "core/error.h"

namespace vktex::test {

inline std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

}  // namespace vktex::test
