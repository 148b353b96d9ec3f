#pragma once
// Text pieces shared by the VTK XML writers.

#include <string>
#include <string_view>

namespace granary::vtk_xml {

/// `text` escaped for use inside a double-quoted XML attribute.
[[nodiscard]] std::string xml_attribute(std::string_view text);
/// The byte_order attribute value for this machine (arrays are written in native order).
[[nodiscard]] std::string_view native_byte_order();

}  // namespace granary::vtk_xml
