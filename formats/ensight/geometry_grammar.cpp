// The geometry grammar of EnSight 6 and Gold (ensight-format.md §3, §4, §8), written once over
// GeometryTokens so that ASCII, C binary and Fortran binary files follow the same rules:
//
//   header:  description description "node id <mode>" "element id <mode>" [extents (Gold)]
//   ES6:     "coordinates" count [id] x y z …   then parts "part N" description sections…
//   Gold:    parts "part" N description ("coordinates" count [ids] x… y… z… | "block" …)
//   section: <element type> count [ids] connectivity  |  "part" …  |  END TIME STEP  |  the end
//
// Structured `block` parts are not decoded: their description goes to unsupported_parts and
// their data are skipped. EnSight 6 parts are cut out of the global node list (geometry_nodes.h).

#include <fmt/format.h>

#include <array>
#include <limits>

#include "core/error.h"
#include "formats/ensight/geometry_nodes.h"
#include "formats/ensight/geometry_reader.h"
#include "formats/ensight/geometry_tokens.h"
#include "formats/ensight/number_field.h"
#include "formats/ensight/step_cursor.h"

namespace granary::ensight {
namespace {

// a * b * c with a ceiling: nullopt if the product exceeds `limit`.
std::optional<std::uint64_t> product_within(std::span<const std::uint64_t> factors,
                                            std::uint64_t limit) {
    std::uint64_t p = 1;
    for (const auto f : factors) {
        if (f != 0 && p > limit / f) {
            return std::nullopt;
        }
        p *= f;
    }
    return p;
}

class GeometryGrammar {
  public:
    GeometryGrammar(std::unique_ptr<GeometryTokens> tokens, Dialect dialect)
        : t_(std::move(tokens)), dialect_(dialect) {}

    Geometry read() {
        header();
        if (dialect_ == Dialect::ensight6) {
            es6_coordinates();
        }
        while (!section()) {
        }
        finish_part();
        t_->finish(g_);
        return std::move(g_);
    }

  private:
    void header();
    IdMode id_line(std::string_view prefix);
    void es6_coordinates();
    bool section();
    void finish_part();
    int part_number(const std::string& kw);
    void part_header(const std::string& kw);
    void gold_coordinates(Part& p);
    bool structured(const std::string& lower, const Part& p);
    StructuredSizes structured_sizes(const BlockShape& shape, const Part& p);
    void element_block(ElementType type, const std::string& kw);
    std::size_t read_counts(std::vector<std::int32_t>& out, std::size_t n, const std::string& what);
    [[nodiscard]] std::int32_t resolve(std::int32_t v) const;
    void resolve_all(std::span<std::int32_t> conn, const ArraySpot& spot,
                     const std::string& what) const;
    [[nodiscard]] std::string bad_node_message(std::int32_t v, const std::string& what) const;

    std::unique_ptr<GeometryTokens> t_;
    Dialect dialect_;
    Geometry g_;
    GlobalNodes nodes_;
    std::optional<Part> part_;
};

void GeometryGrammar::header() {
    g_.description1 = t_->text("the first description line");
    g_.description2 = t_->text("the second description line");
    g_.node_ids = id_line("node id");
    g_.element_ids = id_line("element id");
    if (dialect_ == Dialect::gold && t_->peek_keyword() == "extents") {
        t_->next_keyword("extents");
        std::array<float, 6> extents{};
        t_->floats(extents, 2, "the extents (min max per axis)");
    }
}

IdMode GeometryGrammar::id_line(std::string_view prefix) {
    const auto text = t_->text(fmt::format("the '{} <mode>' line", prefix));
    const auto mode = parse_id_mode(lower_trim(text), prefix);
    if (!mode) {
        t_->fail(fmt::format("expected '{} off|given|assign|ignore', found '{}'", prefix, text));
    }
    return *mode;
}

void GeometryGrammar::es6_coordinates() {
    const auto kw = t_->next_keyword("'coordinates'");
    if (kw != "coordinates") {
        t_->fail(fmt::format("expected 'coordinates' (the EnSight 6 node list), found '{}'",
                             kw.value_or("the end of the file")));
    }
    const bool ids = ids_listed(g_.node_ids);
    const auto nn = t_->node_count(ids, "the node count");
    nodes_.ids.resize(ids ? nn : 0);
    nodes_.xyz.resize(3 * nn);
    const auto spot = t_->node_table(nodes_.ids, nodes_.xyz, "the node list");
    if (g_.node_ids != IdMode::given) {
        nodes_.ids.clear();
        return;
    }
    nodes_.by_id = true;
    if (const auto dup = nodes_.index.build(nodes_.ids)) {
        t_->fail_at(spot, *dup,
                    fmt::format("node id {} is listed twice (node {} and an earlier one)",
                                nodes_.ids[*dup], *dup + 1));
    }
}

// One section: a part header, an element block, or the end. Returns true at the end.
bool GeometryGrammar::section() {
    const auto kw = t_->next_keyword("a keyword");
    if (!kw) {
        if (t_->in_step()) {
            t_->fail("the file ends inside a time step: 'END TIME STEP' is missing");
        }
        return true;
    }
    if (*kw == "end time step") {
        return true;
    }
    if (starts_with_word(*kw, "part")) {
        finish_part();
        part_header(*kw);
        return false;
    }
    const auto type = parse_element_keyword(*kw, dialect_);
    if (!type) {
        t_->fail(fmt::format("expected an {} element type, 'part' or 'END TIME STEP', found '{}'",
                             dialect_name(dialect_), *kw));
    }
    if (!part_) {
        t_->fail(fmt::format("'{}' elements outside any unstructured part", *kw));
    }
    element_block(*type, *kw);
    return false;
}

void GeometryGrammar::finish_part() {
    if (!part_) {
        return;
    }
    if (dialect_ == Dialect::ensight6) {
        localize_es6_part(*part_, nodes_, g_.node_ids == IdMode::given);
    }
    g_.parts.push_back(std::move(*part_));
    part_.reset();
}

// EnSight 6 writes "part N"; Gold writes "part" and N as the next item, though ASCII writers
// also put N on the `part` line.
int GeometryGrammar::part_number(const std::string& kw) {
    if (dialect_ == Dialect::ensight6) {
        const auto n = es6_part_number(kw);
        if (!n) {
            t_->fail(fmt::format("expected 'part <number>', found '{}'", kw));
        }
        return *n;
    }
    if (kw == "part") {
        return t_->part_number(ids_listed(g_.node_ids), "the part number");
    }
    if (!t_->line_based()) {
        t_->fail(fmt::format("expected an {} element type, 'part' or 'END TIME STEP', found '{}'",
                             dialect_name(dialect_), kw));
    }
    const auto n = parse_int32(std::string_view(kw).substr(4));
    if (!n) {
        t_->fail(fmt::format("expected the part number, found '{}'", kw.substr(4)));
    }
    return *n;
}

void GeometryGrammar::part_header(const std::string& kw) {
    Part p;
    p.number = part_number(kw);
    p.name = t_->text(fmt::format("the description of part {}", p.number));
    if (dialect_ == Dialect::ensight6) {
        // Element sections follow directly, or a structured block.
        const auto next = t_->peek_keyword();
        if (next && starts_with_word(*next, "block")) {
            t_->next_keyword("block");
            structured(*next, p);
            return;
        }
        part_ = std::move(p);
        return;
    }
    const auto next =
        t_->next_keyword(fmt::format("'coordinates' or 'block' of part {}", p.number));
    if (next == "coordinates") {
        gold_coordinates(p);
        part_ = std::move(p);
        return;
    }
    if (!next || !structured(*next, p)) {
        t_->fail(fmt::format("expected 'coordinates' or 'block' in part {}, found '{}'", p.number,
                             next.value_or("the end of the file")));
    }
}

void GeometryGrammar::gold_coordinates(Part& p) {
    const bool ids = ids_listed(g_.node_ids);
    const auto what = fmt::format("part {}", p.number);
    const auto nn = t_->node_count(ids, fmt::format("the node count of {}", what));
    if (ids) {
        p.node_ids.resize(nn);
        t_->ints(p.node_ids, 1, fmt::format("the node ids of {}", what));
        if (g_.node_ids != IdMode::given) {
            p.node_ids.clear();
        }
    }
    for (auto* c : {&p.x, &p.y, &p.z}) {
        c->resize(nn);
        t_->floats(*c, 1, fmt::format("the coordinates of {}", what));
    }
}

// Skips a structured part whose `block` line (lower case) was just read.
bool GeometryGrammar::structured(const std::string& lower, const Part& p) {
    std::string bad;
    const auto shape = parse_block(lower, bad);
    if (!shape) {
        return false;
    }
    if (!bad.empty()) {
        t_->fail(fmt::format("part {} '{}': {}; structured parts are not supported", p.number,
                             p.name, bad));
    }
    const auto sizes = structured_sizes(*shape, p);
    t_->skip_structured(*shape, sizes,
                        fmt::format("the structured part {} '{}'", p.number, p.name));
    g_.unsupported_parts.push_back(p.name);
    return true;
}

// Reads the dimensions (i j k, or ranges) and works out what the block stores.
StructuredSizes GeometryGrammar::structured_sizes(const BlockShape& shape, const Part& p) {
    std::array<std::int32_t, 6> raw{};
    const std::size_t ndims = shape.range ? 6 : 3;
    const auto spot = t_->ints(std::span(raw).first(ndims), ndims,
                               fmt::format("the block dimensions of part {}", p.number));
    std::array<std::uint64_t, 3> dims{};
    std::array<std::uint64_t, 3> cell_dims{};
    for (std::size_t d = 0; d < 3; ++d) {
        const std::int64_t n =
            shape.range ? std::int64_t{raw[2 * d + 1]} - raw[2 * d] + 1 : std::int64_t{raw[d]};
        if (n < 0) {
            t_->fail_at(
                spot, shape.range ? 2 * d : d,
                fmt::format("part {} '{}': negative block dimension {}", p.number, p.name, n));
        }
        dims[d] = static_cast<std::uint64_t>(n);
        cell_dims[d] = dims[d] > 1 ? dims[d] - 1 : dims[d];
    }
    // Only the sizes of what is stored are checked against the file (a rectilinear block's
    // node count may well exceed it); here just keep the arithmetic far from overflow.
    constexpr std::uint64_t kHuge = std::uint64_t{1} << 60;
    const auto points = product_within(dims, kHuge);
    const auto cells = product_within(cell_dims, kHuge);
    if (!points || !cells) {
        t_->fail_at(spot, 0,
                    fmt::format("part {} '{}': block of {} x {} x {} nodes is impossibly large",
                                p.number, p.name, dims[0], dims[1], dims[2]));
    }
    StructuredSizes s;
    s.coordinates = shape.rectilinear ? dims[0] + dims[1] + dims[2]
                    : shape.uniform   ? 6
                                      : 3 * *points;
    s.iblanks = shape.iblanked ? *points : 0;
    s.ghosts = shape.with_ghost ? *cells : 0;
    s.points = *points;
    s.cells = *cells;
    return s;
}

void GeometryGrammar::element_block(ElementType type, const std::string& kw) {
    ElementBlock b;
    b.type = type;
    const auto what = fmt::format("{} of part {}", kw, part_->number);
    const bool ids = ids_listed(g_.element_ids);
    const auto npe = static_cast<std::size_t>(std::max(nodes_per_element(type), 0));
    // Values per element: its id and nodes (nsided/nfaced: at least a count).
    const auto ne = t_->count(std::max<std::size_t>(npe, 1) + (ids ? 1 : 0),
                              fmt::format("the element count of {}", what));
    b.ids.resize(ids ? ne : 0);
    const auto ids_what = fmt::format("the element ids of {}", what);
    const auto conn_what = fmt::format("an element of {}", what);
    ArraySpot spot;
    if (npe > 0) {
        b.connectivity.resize(ne * npe);
        spot = t_->element_table(b.ids, b.connectivity, npe, ids_what, conn_what);
    } else {
        // nsided: a node count per polygon. nfaced: a face count per polyhedron, then a node
        // count per face. ASCII puts one polygon / face on a line.
        if (ids) {
            t_->ints(b.ids, 1, ids_what);
        }
        std::size_t total = 0;
        if (type == ElementType::nsided) {
            total = read_counts(b.counts, ne, fmt::format("the node counts of {}", what));
        } else {
            const auto faces =
                read_counts(b.counts, ne, fmt::format("the face counts of {}", what));
            total = read_counts(b.face_counts, faces,
                                fmt::format("the node counts per face of {}", what));
        }
        b.connectivity.resize(total);
        spot = t_->int_rows(b.connectivity, type == ElementType::nsided ? b.counts : b.face_counts,
                            conn_what);
    }
    if (g_.element_ids != IdMode::given) {
        b.ids.clear();
    }
    resolve_all(b.connectivity, spot, conn_what);
    part_->blocks.push_back(std::move(b));
}

// Reads `n` counts that must each be ≥ 0 and sum to at most what the rest of the file holds.
std::size_t GeometryGrammar::read_counts(std::vector<std::int32_t>& out, std::size_t n,
                                         const std::string& what) {
    out.resize(n);
    const auto spot = t_->ints(out, 1, what);
    const std::uint64_t limit = t_->values_left();
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (out[i] < 0) {
            t_->fail_at(spot, i, fmt::format("{}: count {} is negative", what, out[i]));
        }
        sum += static_cast<std::uint64_t>(out[i]);
        if (sum > limit) {
            t_->fail_at(spot, i,
                        fmt::format("{} add up to more than the rest of the file can hold ({} "
                                    "values)",
                                    what, limit));
        }
    }
    return static_cast<std::size_t>(sum);
}

// Maps one connectivity value to a part-local (Gold) or global (EnSight 6) 0-based index;
// -1 if it names no node.
std::int32_t GeometryGrammar::resolve(std::int32_t v) const {
    if (dialect_ == Dialect::ensight6) {
        if (nodes_.by_id) {
            return nodes_.index.find(v);
        }
        return v >= 1 && static_cast<std::size_t>(v) <= nodes_.size() ? v - 1 : -1;
    }
    return v >= 1 && static_cast<std::size_t>(v) <= part_->node_count() ? v - 1 : -1;
}

void GeometryGrammar::resolve_all(std::span<std::int32_t> conn, const ArraySpot& spot,
                                  const std::string& what) const {
    for (std::size_t i = 0; i < conn.size(); ++i) {
        const auto r = resolve(conn[i]);
        if (r < 0) {
            t_->fail_at(spot, i, bad_node_message(conn[i], what));
        }
        conn[i] = r;
    }
}

std::string GeometryGrammar::bad_node_message(std::int32_t v, const std::string& what) const {
    if (dialect_ == Dialect::gold) {
        return fmt::format("{} refers to node {}, but part {} has {} nodes", what, v, part_->number,
                           part_->node_count());
    }
    if (nodes_.by_id) {
        return fmt::format("{} refers to node id {}, which the coordinates list does not hold",
                           what, v);
    }
    return fmt::format("{} refers to node {}, but the coordinates list holds {} nodes", what, v,
                       nodes_.size());
}

}  // namespace

Geometry read_geometry(const StepSource& source, Dialect dialect) {
    check_step_source(source, "read_geometry");
    auto tokens = source.encoding == Encoding::ascii ? ascii_geometry_tokens(source, dialect)
                                                     : binary_geometry_tokens(source, dialect);
    return GeometryGrammar(std::move(tokens), dialect).read();
}

}  // namespace granary::ensight
