#pragma once
// Plain in-memory forms of what EnSight files hold: parts with element blocks, measured
// particles, and variable values. No VTK types; the writer takes these and the reader
// (issue 3) will produce them.

#include <cstdint>
#include <string>
#include <vector>

#include "formats/ensight/element_type.h"

namespace granary::ensight {

/// EnSight 6 (one global node list) or EnSight Gold (nodes per part).
enum class Dialect { ensight6, gold };
/// How numbers are stored in the data files.
enum class Encoding { ascii, c_binary, fortran_binary };
/// Byte order of binary files (ignored for ASCII).
enum class ByteOrder { little, big };
/// How a geometry file treats node/element ids (ensight-format.md §3.1). The writer writes
/// "off" or "given"; readers also meet "assign" (like off) and "ignore" (listed, not used).
enum class IdMode { off, given, assign, ignore };

/// One block of elements of a single type within a part.
struct ElementBlock {
    ElementType type = ElementType::tria3;
    /// Zero-based indices into the owning part's nodes: nodes_per_element(type) per element,
    /// or for nsided the nodes of each polygon in turn, for nfaced the nodes of each face.
    std::vector<std::int32_t> connectivity;
    /// Element ids, one per element; used only when element ids are "given".
    std::vector<std::int32_t> ids;
    /// nsided: nodes per polygon; nfaced: faces per polyhedron. Empty for fixed-size types.
    std::vector<std::int32_t> counts;
    /// nfaced only: nodes per face, all faces of all polyhedra in order.
    std::vector<std::int32_t> face_counts;

    [[nodiscard]] std::size_t element_count() const {
        const int npe = nodes_per_element(type);
        return npe > 0 ? connectivity.size() / static_cast<std::size_t>(npe) : counts.size();
    }
};

/// An unstructured part: its nodes (component arrays) and its element blocks.
struct Part {
    int number = 1;
    std::string name;
    std::vector<float> x, y, z;
    /// Node ids, one per node; used only when node ids are "given".
    std::vector<std::int32_t> node_ids;
    std::vector<ElementBlock> blocks;
    /// Read from EnSight 6 only: each node's 0-based position in the file's global coordinate
    /// list, which per-node variable files follow.
    std::vector<std::int32_t> source_nodes;

    [[nodiscard]] std::size_t node_count() const { return x.size(); }
};

/// Measured (particle) positions of one step, in file order.
struct MeasuredParticles {
    std::vector<std::int32_t> ids;
    /// Interleaved x y z per particle.
    std::vector<float> xyz;

    [[nodiscard]] std::size_t count() const { return ids.size(); }
};

/// Options that fix the bytes of every file of a case.
struct WriteOptions {
    Dialect dialect = Dialect::gold;
    Encoding encoding = Encoding::c_binary;
    ByteOrder byte_order = ByteOrder::little;
    IdMode node_ids = IdMode::given;
    IdMode element_ids = IdMode::given;
};

}  // namespace granary::ensight
