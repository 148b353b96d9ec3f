#include "formats/ensight/geometry_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <limits>
#include <span>
#include <string_view>

#include "core/error.h"
#include "formats/ensight/ascii_input.h"
#include "formats/ensight/binary_input.h"

// Layouts: ensight-format.md §3 (EnSight 6), §4 (Gold), §5 (binary encodings), §8 (quirks).
//
// EnSight 6 parts: the file has one global coordinate list and elements name global nodes (by id
// when ids are given, else by 1-based position). Each returned part holds only the nodes its
// elements use, in ascending global position (file order); `source_nodes` holds those global
// 0-based positions and connectivity is rewritten to 0-based part-local indices.
//
// Structured `block` parts are not decoded: their description goes to unsupported_parts and
// their data are skipped (binary: exact sizes from i j k and the qualifiers; ASCII: the lines up
// to the next `part`, which must all be numbers or the block's own keywords).

namespace granary::ensight {
namespace {

constexpr std::string_view kBlanks = " \t\r\n";

std::string_view trim(std::string_view s) {
    const auto first = s.find_first_not_of(kBlanks);
    if (first == std::string_view::npos) {
        return {};
    }
    const auto last = s.find_last_not_of(kBlanks);
    return s.substr(first, last - first + 1);
}

// Keywords are compared trimmed and in lower case (one allocation per keyword, not per value).
std::string lower_trim(std::string_view s) {
    std::string out(trim(s));
    for (auto& c : out) {
        if (c >= 'A' && c <= 'Z') {
            c = static_cast<char>(c - 'A' + 'a');
        }
    }
    return out;
}

bool starts_with_word(std::string_view text, std::string_view word) {
    return text.substr(0, word.size()) == word &&
           (text.size() == word.size() || text[word.size()] == ' ' || text[word.size()] == '\t');
}

bool is_banner(const std::string& lower) {
    return lower.rfind("c binary", 0) == 0 || lower.rfind("fortran binary", 0) == 0;
}

std::string dialect_name(Dialect d) {
    return d == Dialect::ensight6 ? "EnSight 6" : "EnSight Gold";
}

// "node id given" → given. Returns nullopt if `lower` is not "<prefix> <mode>".
std::optional<IdMode> parse_id_mode(const std::string& lower, std::string_view prefix) {
    if (!starts_with_word(lower, prefix)) {
        return std::nullopt;
    }
    const auto mode = trim(std::string_view(lower).substr(prefix.size()));
    if (mode == "off") {
        return IdMode::off;
    }
    if (mode == "given") {
        return IdMode::given;
    }
    if (mode == "assign") {
        return IdMode::assign;
    }
    if (mode == "ignore") {
        return IdMode::ignore;
    }
    return std::nullopt;
}

bool ids_listed(IdMode mode) {
    return mode == IdMode::given || mode == IdMode::ignore;
}

// The number of an EnSight 6 "part 12" line (lower case, starting with the word "part");
// nullopt if it is missing or not an int.
std::optional<int> es6_part_number(std::string_view lower) {
    const auto v = parse_int(trim(lower.substr(4)));
    if (!v || *v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
        return std::nullopt;
    }
    return static_cast<int>(*v);
}

// The element type named by a keyword line: exact keyword, Gold ghost types g_<type> read as
// <type>. nullopt if it is no element keyword.
std::optional<ElementType> parse_element_keyword(const std::string& lower, Dialect dialect) {
    std::string_view word = lower;
    if (dialect == Dialect::gold && word.substr(0, 2) == "g_") {
        word.remove_prefix(2);
    }
    const auto type = element_type_from_keyword(word);
    if (type && dialect == Dialect::ensight6 &&
        (*type == ElementType::nsided || *type == ElementType::nfaced)) {
        return std::nullopt;  // EnSight 6 has no polygons or polyhedra
    }
    return type;
}

/// The qualifiers of a structured part's `block` line.
struct BlockShape {
    bool rectilinear = false;
    bool uniform = false;
    bool iblanked = false;
    bool with_ghost = false;
    bool range = false;
};

// nullopt if the line is not a block line; error text in `bad` for an unknown qualifier.
std::optional<BlockShape> parse_block(const std::string& lower, std::string& bad) {
    if (!starts_with_word(lower, "block")) {
        return std::nullopt;
    }
    BlockShape s;
    std::string_view rest = std::string_view(lower).substr(5);
    while (true) {
        rest = trim(rest);
        if (rest.empty()) {
            break;
        }
        const auto end = std::min(rest.find_first_of(kBlanks), rest.size());
        const auto word = rest.substr(0, end);
        rest.remove_prefix(end);
        if (word == "curvilinear") {
        } else if (word == "rectilinear") {
            s.rectilinear = true;
        } else if (word == "uniform") {
            s.uniform = true;
        } else if (word == "iblanked") {
            s.iblanked = true;
        } else if (word == "with_ghost") {
            s.with_ghost = true;
        } else if (word == "range") {
            s.range = true;
        } else {
            bad = fmt::format("unknown qualifier '{}' in '{}'", word, lower);
            return s;
        }
    }
    return s;
}

/// An id → 0-based position map: open addressing with linear probing in two flat arrays,
/// sized from the number of ids (never from their values).
class IdIndex {
  public:
    /// Builds the map; returns the position of the first id listed twice, if any.
    std::optional<std::size_t> build(std::span<const std::int32_t> ids) {
        std::size_t cap = 16;
        while (cap < 2 * ids.size()) {
            cap *= 2;
        }
        keys_.assign(cap, 0);
        values_.assign(cap, -1);
        mask_ = cap - 1;
        for (std::size_t i = 0; i < ids.size(); ++i) {
            std::size_t h = slot(ids[i]);
            while (values_[h] >= 0) {
                if (keys_[h] == ids[i]) {
                    return i;
                }
                h = (h + 1) & mask_;
            }
            keys_[h] = ids[i];
            values_[h] = static_cast<std::int32_t>(i);
        }
        return std::nullopt;
    }
    [[nodiscard]] std::int32_t find(std::int32_t id) const {
        if (values_.empty()) {
            return -1;
        }
        std::size_t h = slot(id);
        while (values_[h] >= 0) {
            if (keys_[h] == id) {
                return values_[h];
            }
            h = (h + 1) & mask_;
        }
        return -1;
    }

  private:
    [[nodiscard]] std::size_t slot(std::int32_t id) const {
        std::uint32_t h = static_cast<std::uint32_t>(id) * 2654435761u;
        h ^= h >> 15;
        return static_cast<std::size_t>(h) & mask_;
    }

    std::vector<std::int32_t> keys_;
    std::vector<std::int32_t> values_;
    std::size_t mask_ = 0;
};

/// EnSight 6's global coordinate list and the bookkeeping to cut parts out of it.
struct GlobalNodes {
    std::vector<float> xyz;  // interleaved
    std::vector<std::int32_t> ids;
    bool by_id = false;  // connectivity names ids (node id given)
    IdIndex index;
    std::vector<std::int32_t> local_of;  // scratch: global position → local index, else -1

    [[nodiscard]] std::size_t size() const { return xyz.size() / 3; }
};

// Turns a finished EnSight 6 part, whose connectivity still holds global 0-based positions, into
// one holding only its nodes (ascending global position) with local connectivity.
void localize_es6_part(Part& part, GlobalNodes& g, bool keep_ids) {
    if (g.local_of.size() != g.size()) {
        g.local_of.assign(g.size(), -1);
    }
    std::vector<std::int32_t> used;
    for (const auto& b : part.blocks) {
        for (const auto n : b.connectivity) {
            auto& slot = g.local_of[static_cast<std::size_t>(n)];
            if (slot < 0) {
                slot = 0;
                used.push_back(n);
            }
        }
    }
    std::sort(used.begin(), used.end());
    for (std::size_t i = 0; i < used.size(); ++i) {
        g.local_of[static_cast<std::size_t>(used[i])] = static_cast<std::int32_t>(i);
    }
    for (auto& b : part.blocks) {
        for (auto& n : b.connectivity) {
            n = g.local_of[static_cast<std::size_t>(n)];
        }
    }
    part.x.resize(used.size());
    part.y.resize(used.size());
    part.z.resize(used.size());
    if (keep_ids) {
        part.node_ids.resize(used.size());
    }
    for (std::size_t i = 0; i < used.size(); ++i) {
        const auto n = static_cast<std::size_t>(used[i]);
        part.x[i] = g.xyz[3 * n];
        part.y[i] = g.xyz[3 * n + 1];
        part.z[i] = g.xyz[3 * n + 2];
        if (keep_ids) {
            part.node_ids[i] = g.ids[n];
        }
        g.local_of[n] = -1;
    }
    part.source_nodes = std::move(used);
}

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

// ---------------------------------------------------------------------------------------------
// Binary

class BinaryGeometryReader {
  public:
    BinaryGeometryReader(const StepSource& source, Dialect dialect)
        : in_(source.file,
              source.encoding == Encoding::fortran_binary ? Framing::fortran : Framing::c_binary,
              fortran_order(source), source.offset),
          dialect_(dialect),
          fortran_(source.encoding == Encoding::fortran_binary) {}

    Geometry read() {
        header();
        if (dialect_ == Dialect::ensight6) {
            es6_coordinates();
        }
        bool ended = false;
        while (!ended) {
            ended = section();
        }
        finish_part();
        g_.byte_order = in_.byte_order().value_or(ByteOrder::little);
        g_.end_offset = in_.offset();
        return std::move(g_);
    }

  private:
    static std::optional<ByteOrder> fortran_order(const StepSource& s) {
        if (s.byte_order || s.encoding != Encoding::fortran_binary) {
            return s.byte_order;
        }
        // The first item of a step is an 80-byte string: its record marker gives the order.
        const auto& f = *s.file;
        if (s.offset <= f.size() && f.size() - s.offset >= 4) {
            unsigned char b[4];
            std::memcpy(b, f.data() + s.offset, 4);
            if (b[0] == 80 && b[1] == 0 && b[2] == 0 && b[3] == 0) {
                return ByteOrder::little;
            }
            if (b[3] == 80 && b[0] == 0 && b[1] == 0 && b[2] == 0) {
                return ByteOrder::big;
            }
        }
        return std::nullopt;
    }

    [[noreturn]] void fail_at(std::size_t offset, const std::string& what) const {
        throw FormatError(in_.file().path().string(), std::nullopt, offset, what);
    }

    // The next 80-byte string in lower case, or nullopt at the clean end of the file.
    std::optional<std::string> next_keyword(std::string_view what) {
        if (in_.at_end()) {
            return std::nullopt;
        }
        return lower_trim(in_.string80(what));
    }

    // --- byte order of C binary files, which say nothing about it (§5) ---

    [[nodiscard]] std::optional<std::int32_t> raw_int(std::size_t at, ByteOrder order) const {
        const auto& f = in_.file();
        if (at > f.size() || f.size() - at < 4) {
            return std::nullopt;
        }
        std::uint32_t v = 0;
        std::memcpy(&v, f.data() + at, 4);
        if ((order == ByteOrder::big) != (std::endian::native == std::endian::big)) {
            v = __builtin_bswap32(v);
        }
        return static_cast<std::int32_t>(v);
    }

    [[nodiscard]] std::optional<std::string> raw_keyword(std::size_t at) const {
        const auto& f = in_.file();
        if (at > f.size() || f.size() - at < 80) {
            return std::nullopt;
        }
        std::string_view text(f.data() + at, 80);
        text = text.substr(0, std::min(text.find('\0'), text.size()));
        return lower_trim(text);
    }

    // Whether a node list of `nn` nodes at `at` (its count) read in `order` fits the file and is
    // followed by what may follow it: the end, END TIME STEP, a part or an element section.
    [[nodiscard]] bool coordinates_fit(std::size_t at, ByteOrder order) const {
        const auto nn = raw_int(at, order);
        const std::uint64_t per_node = ids_listed(g_.node_ids) ? 16 : 12;
        if (!nn || *nn < 0 || static_cast<std::uint64_t>(*nn) * per_node > in_.file().size()) {
            return false;
        }
        const std::uint64_t next = at + 4 + static_cast<std::uint64_t>(*nn) * per_node;
        if (next == in_.file().size()) {
            return true;
        }
        const auto kw = raw_keyword(static_cast<std::size_t>(next));
        return kw && (*kw == "end time step" || starts_with_word(*kw, "part") ||
                      parse_element_keyword(*kw, dialect_));
    }

    // Decides an unknown byte order from the next int32, a count or part number, when its two
    // readings differ. An order under which the file's structure holds together wins (checked
    // with `structure` when given); else the smaller non-negative reading (a small number read
    // in the wrong order is huge or negative).
    template <typename Structure>
    void decide_order(Structure&& structure) {
        if (in_.byte_order() || fortran_) {
            return;
        }
        const auto little = raw_int(in_.offset(), ByteOrder::little);
        const auto big = raw_int(in_.offset(), ByteOrder::big);
        if (!little || *little == *big) {
            return;  // reads the same either way; decide later
        }
        const bool little_ok = structure(ByteOrder::little);
        const bool big_ok = structure(ByteOrder::big);
        bool big_wins = *big >= 0 && (*little < 0 || *big < *little);
        if (little_ok != big_ok) {
            big_wins = big_ok;
        }
        const std::int32_t chosen = big_wins ? *big : *little;
        in_.decide_order([chosen](std::int32_t v) { return v == chosen; });
    }

    void decide_order_by_next_int() {
        decide_order([](ByteOrder) { return false; });
    }

    void header() {
        auto first = in_.peek_string80();
        if (first && is_banner(lower_trim(*first))) {
            in_.string80("the 'C Binary' line");
            first = in_.peek_string80();
        }
        if (first && lower_trim(*first) == "begin time step") {
            in_.string80("BEGIN TIME STEP");
            in_step_ = true;
        }
        g_.description1 = in_.string80("the first description line");
        g_.description2 = in_.string80("the second description line");
        g_.node_ids = id_line("node id");
        g_.element_ids = id_line("element id");
        if (dialect_ == Dialect::gold) {
            const auto next = in_.peek_string80();
            if (next && lower_trim(*next) == "extents") {
                in_.string80("extents");
                std::array<float, 6> extents{};
                in_.float32s(extents, "the 6 extents values");
            }
        }
    }

    IdMode id_line(std::string_view prefix) {
        const auto at = in_.offset();
        const auto text = in_.string80(fmt::format("the '{} <mode>' line", prefix));
        const auto mode = parse_id_mode(lower_trim(text), prefix);
        if (!mode) {
            fail_at(at,
                    fmt::format("expected '{} off|given|assign|ignore', found '{}'", prefix, text));
        }
        return *mode;
    }

    void es6_coordinates() {
        const auto at = in_.offset();
        const auto kw = in_.string80("'coordinates'");
        if (lower_trim(kw) != "coordinates") {
            fail_at(at, fmt::format("expected 'coordinates' (the EnSight 6 node list), found '{}'",
                                    kw));
        }
        const bool ids = ids_listed(g_.node_ids);
        decide_order([&](ByteOrder o) { return coordinates_fit(in_.offset(), o); });
        const auto nn = in_.count(ids ? 16 : 12, "the node count");
        if (ids) {
            nodes_.ids.resize(nn);
            in_.int32s(nodes_.ids, "the node ids");
        }
        nodes_.xyz.resize(3 * nn);
        in_.float32s(nodes_.xyz, "the node coordinates");
        if (g_.node_ids == IdMode::given) {
            nodes_.by_id = true;
            if (const auto dup = nodes_.index.build(nodes_.ids)) {
                fail_at(at, fmt::format("node id {} is listed twice (node {} and an earlier one)",
                                        nodes_.ids[*dup], *dup + 1));
            }
        } else if (g_.node_ids == IdMode::ignore) {
            nodes_.ids.clear();
        }
    }

    // One section: a part header, an element block, or the end. Returns true at the end.
    bool section() {
        const auto at = in_.offset();
        if (!in_.at_end() && in_.bytes_left() < (fortran_ ? 88u : 80u)) {
            fail_at(at, fmt::format("the file ends {} bytes in, inside what should be a keyword "
                                    "(an element type, 'part' or 'END TIME STEP')",
                                    in_.bytes_left()));
        }
        const auto kw = next_keyword("a keyword");
        if (!kw) {
            if (in_step_) {
                fail_at(at, "the file ends inside a time step: 'END TIME STEP' is missing");
            }
            return true;
        }
        if (*kw == "end time step") {
            return true;
        }
        if (dialect_ == Dialect::gold ? *kw == "part" : starts_with_word(*kw, "part")) {
            finish_part();
            part_header(*kw, at);
            return false;
        }
        if (const auto type = parse_element_keyword(*kw, dialect_)) {
            if (!part_) {
                fail_at(at, fmt::format("'{}' elements outside any unstructured part", *kw));
            }
            element_block(*type, *kw);
            return false;
        }
        fail_at(at, fmt::format("expected an {} element type, 'part' or 'END TIME STEP', "
                                "found '{}'",
                                dialect_name(dialect_), *kw));
    }

    void finish_part() {
        if (!part_) {
            return;
        }
        if (dialect_ == Dialect::ensight6) {
            localize_es6_part(*part_, nodes_, g_.node_ids == IdMode::given);
        }
        g_.parts.push_back(std::move(*part_));
        part_.reset();
    }

    void part_header(const std::string& kw, std::size_t kw_at) {
        Part p;
        if (dialect_ == Dialect::gold) {
            // The part number, description and "coordinates": check the node count after them.
            decide_order([&](ByteOrder o) {
                const auto at = in_.offset() + 4 + 80;
                return raw_keyword(at) == "coordinates" && coordinates_fit(at + 80, o);
            });
            p.number = in_.int32("the part number");
        } else {
            const auto n = es6_part_number(kw);
            if (!n) {
                fail_at(kw_at, fmt::format("expected 'part <number>', found '{}'", kw));
            }
            p.number = *n;
        }
        const auto part_what = fmt::format("part {}", p.number);
        p.name = in_.string80(fmt::format("the description of {}", part_what));
        const auto at = in_.offset();
        if (dialect_ == Dialect::gold) {
            const auto next =
                in_.string80(fmt::format("'coordinates' or 'block' of {}", part_what));
            const auto lower = lower_trim(next);
            if (lower == "coordinates") {
                gold_coordinates(p, part_what);
                part_ = std::move(p);
                return;
            }
            if (!structured(lower, at, p)) {
                fail_at(at, fmt::format("expected 'coordinates' or 'block' in {}, found '{}'",
                                        part_what, next));
            }
            return;
        }
        // EnSight 6: element sections follow directly, or a structured block.
        const auto next = in_.peek_string80();
        if (next) {
            const auto lower = lower_trim(*next);
            if (starts_with_word(lower, "block")) {
                in_.string80("block");
                structured(lower, at, p);
                return;
            }
        }
        part_ = std::move(p);
    }

    void gold_coordinates(Part& p, const std::string& part_what) {
        const bool ids = ids_listed(g_.node_ids);
        const auto nn = in_.count(ids ? 16 : 12, fmt::format("the node count of {}", part_what));
        if (ids) {
            p.node_ids.resize(nn);
            in_.int32s(p.node_ids, fmt::format("the node ids of {}", part_what));
            if (g_.node_ids != IdMode::given) {
                p.node_ids.clear();
            }
        }
        for (auto* c : {&p.x, &p.y, &p.z}) {
            c->resize(nn);
            in_.float32s(*c, fmt::format("the coordinates of {}", part_what));
        }
    }

    // Skips a structured part whose `block` line (lower case) was just read at `at`.
    bool structured(const std::string& lower, std::size_t at, const Part& p) {
        std::string bad;
        const auto shape = parse_block(lower, bad);
        if (!shape) {
            return false;
        }
        if (!bad.empty()) {
            fail_at(at, fmt::format("part {} '{}': {}; structured parts are not supported",
                                    p.number, p.name, bad));
        }
        decide_order_by_next_int();
        const auto dims_at = in_.offset();
        std::array<std::int32_t, 6> raw{};
        const std::size_t ndims = shape->range ? 6 : 3;
        in_.int32s(std::span(raw).first(ndims),
                   fmt::format("the block dimensions of part {}", p.number));
        std::array<std::uint64_t, 3> dims{};
        std::array<std::uint64_t, 3> cell_dims{};
        for (std::size_t d = 0; d < 3; ++d) {
            const std::int64_t n =
                shape->range ? std::int64_t{raw[2 * d + 1]} - raw[2 * d] + 1 : std::int64_t{raw[d]};
            if (n < 0) {
                fail_at(dims_at, fmt::format("part {} '{}': negative block dimension {}", p.number,
                                             p.name, n));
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
            fail_at(dims_at, fmt::format("part {} '{}': block of {} x {} x {} nodes is "
                                         "impossibly large",
                                         p.number, p.name, dims[0], dims[1], dims[2]));
        }
        std::uint64_t coords = 3 * *points;
        if (shape->rectilinear) {
            coords = dims[0] + dims[1] + dims[2];
        } else if (shape->uniform) {
            coords = 6;
        }
        const auto what = fmt::format("the block data of part {} '{}'", p.number, p.name);
        skip_values(coords, what);
        if (shape->iblanked) {
            skip_values(*points, what);
        }
        if (shape->with_ghost) {
            optional_keyword("ghost_flags");
            skip_values(*cells, what);
        }
        if (optional_keyword("node_ids")) {
            skip_values(*points, what);
        }
        if (optional_keyword("element_ids")) {
            skip_values(*cells, what);
        }
        g_.unsupported_parts.push_back(p.name);
        return true;
    }

    bool optional_keyword(std::string_view word) {
        const auto next = in_.peek_string80();
        if (next && lower_trim(*next) == word) {
            in_.string80(word);
            return true;
        }
        return false;
    }

    // Skips `n` 4-byte values: raw bytes in C binary, whole records in Fortran.
    void skip_values(std::uint64_t n, const std::string& what) {
        if (n > in_.bytes_left() / 4) {
            in_.fail(fmt::format("expected {} ({} values) but only {} bytes are left", what, n,
                                 in_.bytes_left()));
        }
        auto bytes = static_cast<std::size_t>(4 * n);
        if (!fortran_) {
            in_.skip(bytes, what);
            return;
        }
        while (bytes > 0) {
            if (in_.bytes_left() < 4) {
                in_.fail(fmt::format("expected a Fortran record marker in {}", what));
            }
            std::uint32_t marker = 0;
            std::memcpy(&marker, in_.file().data() + in_.offset(), 4);
            const bool swap = (in_.byte_order().value_or(ByteOrder::little) == ByteOrder::big) !=
                              (std::endian::native == std::endian::big);
            if (swap) {
                marker = __builtin_bswap32(marker);
            }
            if (marker == 0 || marker % 4 != 0 || marker > bytes) {
                in_.fail(
                    fmt::format("Fortran record of {} bytes inside {} where at most {} "
                                "bytes remain of it",
                                marker, what, bytes));
            }
            in_.skip(marker, what);
            bytes -= marker;
        }
    }

    // Maps one connectivity value to a part-local (Gold) or global (EnSight 6) 0-based index;
    // -1 if it names no node.
    [[nodiscard]] std::int32_t resolve(std::int32_t v) const {
        if (dialect_ == Dialect::ensight6) {
            if (nodes_.by_id) {
                return nodes_.index.find(v);
            }
            return v >= 1 && static_cast<std::size_t>(v) <= nodes_.size() ? v - 1 : -1;
        }
        return v >= 1 && static_cast<std::size_t>(v) <= part_->node_count() ? v - 1 : -1;
    }

    void resolve_all(std::span<std::int32_t> conn, std::size_t data_at, const std::string& what) {
        for (std::size_t i = 0; i < conn.size(); ++i) {
            const auto r = resolve(conn[i]);
            if (r < 0) {
                fail_at(data_at + 4 * i, bad_node_message(conn[i], what));
            }
            conn[i] = r;
        }
    }

    [[nodiscard]] std::string bad_node_message(std::int32_t v, const std::string& what) const {
        if (dialect_ == Dialect::ensight6) {
            if (nodes_.by_id) {
                return fmt::format(
                    "{} refers to node id {}, which the coordinates list does not "
                    "hold",
                    what, v);
            }
            return fmt::format("{} refers to node {}, but the coordinates list holds {} nodes",
                               what, v, nodes_.size());
        }
        return fmt::format("{} refers to node {}, but part {} has {} nodes", what, v, part_->number,
                           part_->node_count());
    }

    // Reads `n` counts that must each be ≥ 0 and sum to at most what the rest of the file holds.
    std::size_t read_counts(std::vector<std::int32_t>& out, std::size_t n,
                            const std::string& what) {
        out.resize(n);
        const auto data_at = in_.offset() + (fortran_ ? 4 : 0);
        in_.int32s(out, what);
        std::uint64_t sum = 0;
        const std::uint64_t limit = in_.bytes_left() / 4;
        for (std::size_t i = 0; i < n; ++i) {
            if (out[i] < 0) {
                fail_at(data_at + 4 * i, fmt::format("{}: count {} is negative", what, out[i]));
            }
            sum += static_cast<std::uint64_t>(out[i]);
            if (sum > limit) {
                fail_at(data_at + 4 * i,
                        fmt::format("{} add up to more than the {} values that the rest of the "
                                    "file can hold",
                                    what, limit));
            }
        }
        return static_cast<std::size_t>(sum);
    }

    void element_block(ElementType type, const std::string& kw) {
        ElementBlock b;
        b.type = type;
        const auto what = fmt::format("{} of part {}", kw, part_->number);
        const bool ids = ids_listed(g_.element_ids);
        const int npe = nodes_per_element(type);
        const std::size_t per_element =
            (npe > 0 ? 4 * static_cast<std::size_t>(npe) : 4) + (ids ? 4 : 0);
        const auto ne = in_.count(per_element, fmt::format("the element count of {}", what));
        if (ids) {
            b.ids.resize(ne);
            in_.int32s(b.ids, fmt::format("the element ids of {}", what));
            if (g_.element_ids != IdMode::given) {
                b.ids.clear();
            }
        }
        std::size_t nconn = ne * static_cast<std::size_t>(npe);
        if (type == ElementType::nsided) {
            nconn = read_counts(b.counts, ne, fmt::format("the node counts of {}", what));
        } else if (type == ElementType::nfaced) {
            const auto faces =
                read_counts(b.counts, ne, fmt::format("the face counts of {}", what));
            nconn = read_counts(b.face_counts, faces,
                                fmt::format("the node counts per face of {}", what));
        }
        b.connectivity.resize(nconn);
        const auto data_at = in_.offset() + (fortran_ ? 4 : 0);
        const auto conn_what = fmt::format("the connectivity of {}", what);
        in_.int32s(b.connectivity, conn_what);
        resolve_all(b.connectivity, data_at, conn_what);
        part_->blocks.push_back(std::move(b));
    }

    BinaryInput in_;
    Dialect dialect_;
    bool fortran_;
    bool in_step_ = false;
    Geometry g_;
    GlobalNodes nodes_;
    std::optional<Part> part_;
};

// ---------------------------------------------------------------------------------------------
// ASCII

// Cuts one EnSight 6 node line ([id %8d] x y z %12.5e) by columns; false if it does not fit.
bool node_line_fixed(std::string_view body, bool has_id, std::int32_t& id,
                     std::span<float, 3> xyz) {
    const std::size_t lead = has_id ? 8 : 0;
    if (body.size() <= lead + 24 || body.size() > lead + 36) {
        return false;
    }
    if (has_id) {
        const auto v = parse_int(body.substr(0, 8));
        if (!v || *v < std::numeric_limits<std::int32_t>::min() ||
            *v > std::numeric_limits<std::int32_t>::max()) {
            return false;
        }
        id = static_cast<std::int32_t>(*v);
    }
    for (std::size_t k = 0; k < 3; ++k) {
        const auto v = parse_float(body.substr(lead + 12 * k, 12));
        if (!v) {
            return false;
        }
        xyz[k] = *v;
    }
    return true;
}

// The same line split on blanks (writers that ignore the widths).
bool node_line_free(std::string_view body, bool has_id, std::int32_t& id, std::span<float, 3> xyz) {
    std::array<std::string_view, 4> tokens;
    const std::size_t want = has_id ? 4 : 3;
    std::size_t n = 0;
    std::size_t i = 0;
    while (i < body.size()) {
        while (i < body.size() && (body[i] == ' ' || body[i] == '\t')) {
            ++i;
        }
        if (i == body.size()) {
            break;
        }
        const auto start = i;
        while (i < body.size() && body[i] != ' ' && body[i] != '\t') {
            ++i;
        }
        if (n == want) {
            return false;
        }
        tokens[n++] = body.substr(start, i - start);
    }
    if (n != want) {
        return false;
    }
    std::size_t t = 0;
    if (has_id) {
        const auto v = parse_int(tokens[t++]);
        if (!v || *v < std::numeric_limits<std::int32_t>::min() ||
            *v > std::numeric_limits<std::int32_t>::max()) {
            return false;
        }
        id = static_cast<std::int32_t>(*v);
    }
    for (std::size_t k = 0; k < 3; ++k) {
        const auto v = parse_float(tokens[t++]);
        if (!v) {
            return false;
        }
        xyz[k] = *v;
    }
    return true;
}

bool numeric_line(std::string_view s) {
    for (const char c : s) {
        if (!((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E' ||
              c == ' ' || c == '\t' || c == '\r')) {
            return false;
        }
    }
    return true;
}

class AsciiGeometryReader {
  public:
    AsciiGeometryReader(const StepSource& source, Dialect dialect)
        : in_(source.file, skip_bom(source), source.first_line),
          dialect_(dialect),
          iw_(dialect == Dialect::ensight6 ? 8 : 10) {}

    Geometry read() {
        header();
        if (dialect_ == Dialect::ensight6) {
            es6_coordinates();
        }
        bool ended = false;
        while (!ended) {
            ended = section();
        }
        finish_part();
        g_.end_offset = in_.offset();
        g_.end_line = in_.line_number() + 1;
        return std::move(g_);
    }

  private:
    static std::size_t skip_bom(const StepSource& s) {
        const auto v = s.file->view();
        if (s.offset == 0 && v.substr(0, 3) == "\xEF\xBB\xBF") {
            return 3;
        }
        return s.offset;
    }

    // An upper bound on how many numbers the rest of the file can hold: each needs a character
    // and a separator (blank or line end), except the very last. A count implying more cannot be
    // right, so nothing is allocated from it.
    [[nodiscard]] std::size_t values_left() const {
        return (in_.file().size() - std::min(in_.offset(), in_.file().size()) + 1) / 2;
    }

    // Skips blank lines; the next line in lower case, or nullopt at the end of the file.
    std::optional<std::string> next_keyword(std::string_view what) {
        while (true) {
            const auto peek = in_.peek_line();
            if (!peek) {
                return std::nullopt;
            }
            if (!trim(*peek).empty()) {
                return lower_trim(in_.line(what));
            }
            in_.line(what);
        }
    }

    void header() {
        const auto first = in_.peek_line();
        if (first && lower_trim(*first) == "begin time step") {
            in_.line("BEGIN TIME STEP");
            in_step_ = true;
        }
        g_.description1 = std::string(trim(in_.line("the first description line")));
        g_.description2 = std::string(trim(in_.line("the second description line")));
        g_.node_ids = id_line("node id");
        g_.element_ids = id_line("element id");
        if (dialect_ == Dialect::gold) {
            const auto next = in_.peek_line();
            if (next && lower_trim(*next) == "extents") {
                in_.line("extents");
                std::array<float, 2> pair{};
                for (int i = 0; i < 3; ++i) {
                    in_.split_floats(in_.line("an extents line"), pair, 12,
                                     "an extents line (min max)");
                }
            }
        }
    }

    IdMode id_line(std::string_view prefix) {
        const auto text = in_.line(fmt::format("the '{} <mode>' line", prefix));
        const auto mode = parse_id_mode(lower_trim(text), prefix);
        if (!mode) {
            in_.fail(fmt::format("expected '{} off|given|assign|ignore', found '{}'", prefix,
                                 trim(text)));
        }
        return *mode;
    }

    void es6_coordinates() {
        const auto kw = next_keyword("'coordinates'");
        if (kw != "coordinates") {
            in_.fail(fmt::format("expected 'coordinates' (the EnSight 6 node list), found '{}'",
                                 kw.value_or("the end of the file")));
        }
        const bool ids = ids_listed(g_.node_ids);
        const auto nn = in_.count_line(values_left() / (ids ? 4 : 3), "the node count");
        if (ids) {
            nodes_.ids.resize(nn);
        }
        nodes_.xyz.resize(3 * nn);
        const auto first_line = in_.line_number() + 1;
        std::int32_t id = 0;
        for (std::size_t i = 0; i < nn; ++i) {
            const auto text = in_.line("a node line");
            const auto body = text.substr(0, text.find_last_not_of(kBlanks) + 1);
            const std::span<float, 3> xyz(nodes_.xyz.data() + 3 * i, 3);
            if (!node_line_fixed(body, ids, id, xyz) && !node_line_free(body, ids, id, xyz)) {
                in_.fail(fmt::format("expected a node line ({}x y z), found '{}'", ids ? "id " : "",
                                     text.substr(0, 120)));
            }
            if (ids) {
                nodes_.ids[i] = id;
            }
        }
        if (g_.node_ids == IdMode::given) {
            nodes_.by_id = true;
            if (const auto dup = nodes_.index.build(nodes_.ids)) {
                throw FormatError(in_.file().path().string(), first_line + *dup, std::nullopt,
                                  fmt::format("node id {} is listed twice", nodes_.ids[*dup]));
            }
        } else {
            nodes_.ids.clear();
        }
    }

    bool section() {
        const auto kw = next_keyword("a keyword");
        if (!kw) {
            if (in_step_) {
                in_.fail("the file ends inside a time step: 'END TIME STEP' is missing");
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
        if (const auto type = parse_element_keyword(*kw, dialect_)) {
            if (!part_) {
                in_.fail(fmt::format("'{}' elements outside any unstructured part", *kw));
            }
            element_block(*type, *kw);
            return false;
        }
        in_.fail(fmt::format("expected an {} element type, 'part' or 'END TIME STEP', found '{}'",
                             dialect_name(dialect_), *kw));
    }

    void finish_part() {
        if (!part_) {
            return;
        }
        if (dialect_ == Dialect::ensight6) {
            localize_es6_part(*part_, nodes_, g_.node_ids == IdMode::given);
        }
        g_.parts.push_back(std::move(*part_));
        part_.reset();
    }

    int part_number_from(std::string_view text) {
        const auto v = parse_int(text);
        if (!v || *v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
            in_.fail(fmt::format("expected the part number, found '{}'", trim(text)));
        }
        return static_cast<int>(*v);
    }

    void part_header(const std::string& kw) {
        Part p;
        if (dialect_ == Dialect::gold) {
            // The number sits on its own line; accept it on the `part` line too.
            p.number = kw == "part" ? part_number_from(in_.line("the part number"))
                                    : part_number_from(std::string_view(kw).substr(4));
        } else {
            const auto n = es6_part_number(kw);
            if (!n) {
                in_.fail(fmt::format("expected 'part <number>', found '{}'", kw));
            }
            p.number = *n;
        }
        p.name = std::string(trim(in_.line(fmt::format("the description of part {}", p.number))));
        if (dialect_ == Dialect::gold) {
            const auto next =
                next_keyword(fmt::format("'coordinates' or 'block' of part {}", p.number));
            if (next == "coordinates") {
                gold_coordinates(p);
                part_ = std::move(p);
                return;
            }
            if (!next || !structured(*next, p)) {
                in_.fail(fmt::format("expected 'coordinates' or 'block' in part {}, found '{}'",
                                     p.number, next.value_or("the end of the file")));
            }
            return;
        }
        const auto next = in_.peek_line();
        if (next && starts_with_word(lower_trim(*next), "block")) {
            structured(lower_trim(in_.line("block")), p);
            return;
        }
        part_ = std::move(p);
    }

    void gold_coordinates(Part& p) {
        const bool ids = ids_listed(g_.node_ids);
        const auto what = fmt::format("part {}", p.number);
        const auto nn = in_.count_line(values_left() / (ids ? 4 : 3),
                                       fmt::format("the node count of {}", what));
        if (ids) {
            p.node_ids.resize(nn);
            in_.ints(p.node_ids, 1, iw_, fmt::format("a node id of {}", what));
            if (g_.node_ids != IdMode::given) {
                p.node_ids.clear();
            }
        }
        for (auto* c : {&p.x, &p.y, &p.z}) {
            c->resize(nn);
            in_.floats(*c, 1, 12, fmt::format("a coordinate of {}", what));
        }
    }

    // Skips a structured part: checks the dimensions line, then skips the lines up to the next
    // part, which must hold only numbers or the block's own keywords.
    bool structured(const std::string& lower, const Part& p) {
        std::string bad;
        const auto shape = parse_block(lower, bad);
        if (!shape) {
            return false;
        }
        if (!bad.empty()) {
            in_.fail(fmt::format("part {} '{}': {}; structured parts are not supported", p.number,
                                 p.name, bad));
        }
        std::array<std::int32_t, 6> dims{};
        in_.split_ints(in_.line("the block dimensions"),
                       std::span(dims).first(shape->range ? 6 : 3), iw_,
                       fmt::format("the block dimensions of part {}", p.number));
        while (const auto peek = in_.peek_line()) {
            const auto l = lower_trim(*peek);
            if (l == "end time step" || starts_with_word(l, "part")) {
                break;
            }
            const auto text = in_.line("the block data");
            if (!numeric_line(text) && l != "ghost_flags" && l != "node_ids" &&
                l != "element_ids") {
                in_.fail(
                    fmt::format("unexpected line '{}' in the structured part {} '{}' "
                                "(structured parts are not supported, only skipped)",
                                trim(text).substr(0, 80), p.number, p.name));
            }
        }
        g_.unsupported_parts.push_back(p.name);
        return true;
    }

    [[nodiscard]] std::int32_t resolve(std::int32_t v) const {
        if (dialect_ == Dialect::ensight6) {
            if (nodes_.by_id) {
                return nodes_.index.find(v);
            }
            return v >= 1 && static_cast<std::size_t>(v) <= nodes_.size() ? v - 1 : -1;
        }
        return v >= 1 && static_cast<std::size_t>(v) <= part_->node_count() ? v - 1 : -1;
    }

    // Resolves the values just read from the current line.
    void resolve_line(std::span<std::int32_t> conn, const std::string& what) {
        for (auto& v : conn) {
            const auto r = resolve(v);
            if (r < 0) {
                if (dialect_ == Dialect::ensight6 && nodes_.by_id) {
                    in_.fail(
                        fmt::format("{} refers to node id {}, which the coordinates list "
                                    "does not hold",
                                    what, v));
                }
                if (dialect_ == Dialect::ensight6) {
                    in_.fail(
                        fmt::format("{} refers to node {}, but the coordinates list holds {} "
                                    "nodes",
                                    what, v, nodes_.size()));
                }
                in_.fail(fmt::format("{} refers to node {}, but part {} has {} nodes", what, v,
                                     part_->number, part_->node_count()));
            }
            v = r;
        }
    }

    // Reads `n` counts (one per line), each ≥ 0, summing to at most what the rest can hold.
    std::size_t read_counts(std::vector<std::int32_t>& out, std::size_t n,
                            const std::string& what) {
        out.resize(n);
        std::uint64_t sum = 0;
        for (std::size_t i = 0; i < n; ++i) {
            in_.split_ints(in_.line(what), std::span(out).subspan(i, 1), iw_, what);
            if (out[i] < 0) {
                in_.fail(fmt::format("{}: count {} is negative", what, out[i]));
            }
            sum += static_cast<std::uint64_t>(out[i]);
        }
        // Each value needs at least a digit and a separator.
        if (sum > values_left()) {
            in_.fail(
                fmt::format("{} add up to {}, more than the rest of the file can hold", what, sum));
        }
        return static_cast<std::size_t>(sum);
    }

    void element_block(ElementType type, const std::string& kw) {
        ElementBlock b;
        b.type = type;
        const auto what = fmt::format("{} of part {}", kw, part_->number);
        const bool ids = ids_listed(g_.element_ids);
        const int npe = nodes_per_element(type);
        // Values per element: its id and nodes (nsided/nfaced: at least a count).
        const auto per_element = static_cast<std::size_t>(std::max(npe, 1)) + (ids ? 1 : 0);
        const auto ne = in_.count_line(values_left() / per_element,
                                       fmt::format("the element count of {}", what));
        const auto conn_what = fmt::format("an element of {}", what);
        if (dialect_ == Dialect::ensight6) {
            // One element per line: [id] n1 n2 … in %8d columns.
            const auto fields = static_cast<std::size_t>(npe) + (ids ? 1 : 0);
            const auto ids_given = g_.element_ids == IdMode::given;
            if (ids_given) {
                b.ids.resize(ne);
            }
            b.connectivity.resize(ne * static_cast<std::size_t>(npe));
            std::array<std::int32_t, 21> row{};
            const auto row_span = std::span(row).first(fields);
            for (std::size_t e = 0; e < ne; ++e) {
                in_.split_ints(in_.line(conn_what), row_span, iw_, conn_what);
                const auto conn = row_span.subspan(ids ? 1 : 0);
                resolve_line(conn, conn_what);
                if (ids_given) {
                    b.ids[e] = row[0];
                }
                std::copy(conn.begin(), conn.end(),
                          b.connectivity.begin() +
                              static_cast<std::ptrdiff_t>(e * static_cast<std::size_t>(npe)));
            }
            part_->blocks.push_back(std::move(b));
            return;
        }
        if (ids) {
            b.ids.resize(ne);
            in_.ints(b.ids, 1, iw_, fmt::format("an element id of {}", what));
            if (g_.element_ids != IdMode::given) {
                b.ids.clear();
            }
        }
        if (npe > 0) {
            b.connectivity.resize(ne * static_cast<std::size_t>(npe));
            for (std::size_t e = 0; e < ne; ++e) {
                const auto conn =
                    std::span(b.connectivity)
                        .subspan(e * static_cast<std::size_t>(npe), static_cast<std::size_t>(npe));
                in_.split_ints(in_.line(conn_what), conn, iw_, conn_what);
                resolve_line(conn, conn_what);
            }
        } else {
            // nsided: counts per polygon, one polygon per line. nfaced: faces per polyhedron,
            // nodes per face, one face per line.
            std::span<const std::int32_t> per_line;
            std::size_t total = 0;
            if (type == ElementType::nsided) {
                total = read_counts(b.counts, ne, fmt::format("the node counts of {}", what));
                per_line = b.counts;
            } else {
                const auto faces =
                    read_counts(b.counts, ne, fmt::format("the face counts of {}", what));
                total = read_counts(b.face_counts, faces,
                                    fmt::format("the node counts per face of {}", what));
                per_line = b.face_counts;
            }
            b.connectivity.resize(total);
            std::size_t at = 0;
            for (const auto n : per_line) {
                const auto conn =
                    std::span(b.connectivity).subspan(at, static_cast<std::size_t>(n));
                in_.split_ints(in_.line(conn_what), conn, iw_, conn_what);
                resolve_line(conn, conn_what);
                at += static_cast<std::size_t>(n);
            }
        }
        part_->blocks.push_back(std::move(b));
    }

    AsciiInput in_;
    Dialect dialect_;
    int iw_;
    bool in_step_ = false;
    Geometry g_;
    GlobalNodes nodes_;
    std::optional<Part> part_;
};

}  // namespace

Geometry read_geometry(const StepSource& source, Dialect dialect) {
    if (!source.file) {
        throw ValueError("read_geometry: no file given");
    }
    if (source.offset > source.file->size()) {
        throw FormatError(source.file->path().string(), std::nullopt, source.offset,
                          fmt::format("the step starts beyond the end of the file ({} bytes)",
                                      source.file->size()));
    }
    if (source.encoding == Encoding::ascii) {
        return AsciiGeometryReader(source, dialect).read();
    }
    return BinaryGeometryReader(source, dialect).read();
}

}  // namespace granary::ensight
