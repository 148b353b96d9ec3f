#include "formats/vtk_xml/xml_text.h"

#include <bit>

namespace granary::vtk_xml {

std::string xml_attribute(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            // Attribute-value normalisation would turn raw whitespace controls into spaces.
            case '\n':
                out += "&#10;";
                break;
            case '\r':
                out += "&#13;";
                break;
            case '\t':
                out += "&#9;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string_view native_byte_order() {
    return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
}

}  // namespace granary::vtk_xml
