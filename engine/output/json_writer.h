// A minimal streaming JSON writer for reports: objects, arrays, strings
// (escaped per RFC 8259), numbers (doubles with 10 significant digits — reports are for people and scripts, not bit-exact
// interchange; non-finite numbers become null), booleans. Misuse (a value
// without a key inside an object, unbalanced end) throws vktex::Error.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vktex {

class JsonWriter {
public:
    JsonWriter& beginObject();
    JsonWriter& endObject();
    JsonWriter& beginArray();
    JsonWriter& endArray();
    JsonWriter& key(std::string_view name);
    JsonWriter& value(std::string_view text);
    JsonWriter& value(const char* text) { return value(std::string_view(text)); }
    JsonWriter& value(double number);
    JsonWriter& value(int64_t number);
    JsonWriter& value(uint64_t number);
    JsonWriter& value(int number) { return value(static_cast<int64_t>(number)); }
    JsonWriter& value(bool flag);
    // The document; throws if an object or array is still open.
    std::string str() const;

private:
    void beforeValue();
    void newline();
    void writeString(std::string_view text);
    std::string m_out;
    struct Level {
        bool object = false;
        bool empty = true;
        bool key_pending = false;
    };
    std::vector<Level> m_stack;
};

}  // namespace vktex
