#include "output/json_writer.h"

#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace vktex {

void JsonWriter::newline() {
    m_out += '\n';
    m_out.append(2 * m_stack.size(), ' ');
}

void JsonWriter::beforeValue() {
    if (m_stack.empty()) {
        if (!m_out.empty()) throw Error("JSON writer: a second top-level value");
        return;
    }
    Level& level = m_stack.back();
    if (level.object) {
        if (!level.key_pending) throw Error("JSON writer: a value inside an object needs a key first");
        level.key_pending = false;
        return;
    }
    if (!level.empty) m_out += ',';
    level.empty = false;
    newline();
}

JsonWriter& JsonWriter::beginObject() {
    beforeValue();
    m_out += '{';
    m_stack.push_back({true, true, false});
    return *this;
}

JsonWriter& JsonWriter::beginArray() {
    beforeValue();
    m_out += '[';
    m_stack.push_back({false, true, false});
    return *this;
}

JsonWriter& JsonWriter::endObject() {
    if (m_stack.empty() || !m_stack.back().object || m_stack.back().key_pending)
        throw Error("JSON writer: endObject without a matching open object");
    const bool empty = m_stack.back().empty;
    m_stack.pop_back();
    if (!empty) newline();
    m_out += '}';
    return *this;
}

JsonWriter& JsonWriter::endArray() {
    if (m_stack.empty() || m_stack.back().object) throw Error("JSON writer: endArray without a matching open array");
    const bool empty = m_stack.back().empty;
    m_stack.pop_back();
    if (!empty) newline();
    m_out += ']';
    return *this;
}

JsonWriter& JsonWriter::key(std::string_view name) {
    if (m_stack.empty() || !m_stack.back().object || m_stack.back().key_pending)
        throw Error(cat("JSON writer: key '", name, "' outside an object or after another key"));
    Level& level = m_stack.back();
    if (!level.empty) m_out += ',';
    level.empty = false;
    newline();
    writeString(name);
    m_out += ": ";
    m_stack.back().key_pending = true;
    return *this;
}

JsonWriter& JsonWriter::value(std::string_view text) {
    beforeValue();
    writeString(text);
    return *this;
}

void JsonWriter::writeString(std::string_view text) {
    m_out += '"';
    for (const char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        switch (c) {
            case '"': m_out += "\\\""; break;
            case '\\': m_out += "\\\\"; break;
            case '\n': m_out += "\\n"; break;
            case '\r': m_out += "\\r"; break;
            case '\t': m_out += "\\t"; break;
            default:
                if (c < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    m_out += buf;
                } else {
                    m_out += ch;
                }
        }
    }
    m_out += '"';
}

JsonWriter& JsonWriter::value(double number) {
    beforeValue();
    if (!std::isfinite(number)) {
        m_out += "null";
        return *this;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", number);
    m_out += buf;
    return *this;
}

JsonWriter& JsonWriter::value(int64_t number) {
    beforeValue();
    m_out += std::to_string(number);
    return *this;
}

JsonWriter& JsonWriter::value(uint64_t number) {
    beforeValue();
    m_out += std::to_string(number);
    return *this;
}

JsonWriter& JsonWriter::value(bool flag) {
    beforeValue();
    m_out += flag ? "true" : "false";
    return *this;
}

std::string JsonWriter::str() const {
    if (!m_stack.empty()) throw Error("JSON writer: document has an unclosed object or array");
    return m_out + "\n";
}

}  // namespace vktex
