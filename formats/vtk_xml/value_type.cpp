#include "formats/vtk_xml/value_type.h"

namespace granary::vtk_xml {

std::size_t size_of(ValueType type) {
    switch (type) {
        case ValueType::uint8:
            return 1;
        case ValueType::float32:
        case ValueType::int32:
        case ValueType::uint32:
            return 4;
        case ValueType::float64:
        case ValueType::int64:
        case ValueType::uint64:
            return 8;
    }
    return 0;
}

std::string_view vtk_name(ValueType type) {
    switch (type) {
        case ValueType::float32:
            return "Float32";
        case ValueType::float64:
            return "Float64";
        case ValueType::int32:
            return "Int32";
        case ValueType::uint32:
            return "UInt32";
        case ValueType::int64:
            return "Int64";
        case ValueType::uint64:
            return "UInt64";
        case ValueType::uint8:
            return "UInt8";
    }
    return "?";
}

}  // namespace granary::vtk_xml
