#include "formats/store/chunk_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace granary::store {

static_assert(std::endian::native == std::endian::little,
              "the store is little-endian and written with memcpy");

namespace {

constexpr std::size_t kEntryFixedSize = 48;
constexpr std::size_t kMaxNameLength = 4096;

template <typename T>
void put(std::vector<std::byte>& out, T v) {
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
}

template <typename T>
T get(std::span<const std::byte> in, std::size_t at) {
    T v;
    std::memcpy(&v, in.data() + at, sizeof(T));
    return v;
}

std::string os_error() {
    return std::strerror(errno);
}

void read_all(int fd, void* data, std::size_t n, std::uint64_t offset,
              const std::filesystem::path& path) {
    auto* p = static_cast<char*>(data);
    while (n > 0) {
        const auto r = ::pread(fd, p, n, static_cast<off_t>(offset));
        if (r < 0 && errno == EINTR) {
            continue;
        }
        if (r <= 0) {
            throw FormatError(path.string(), std::nullopt, offset,
                              r == 0 ? fmt::format("the file ends: {} more bytes expected", n)
                                     : fmt::format("cannot read: {}", os_error()));
        }
        p += r;
        n -= static_cast<std::size_t>(r);
        offset += static_cast<std::uint64_t>(r);
    }
}

std::vector<std::byte> encode_directory(const std::vector<BlockEntry>& entries) {
    std::vector<std::byte> out;
    put<std::uint32_t>(out, static_cast<std::uint32_t>(entries.size()));
    for (const auto& e : entries) {
        put<std::uint16_t>(out, static_cast<std::uint16_t>(e.key.kind));
        put<std::uint8_t>(out, static_cast<std::uint8_t>(e.codec));
        put<std::uint8_t>(out, static_cast<std::uint8_t>(e.type));
        put<std::uint8_t>(out, e.components);
        put<std::uint8_t>(out, 0);
        put<std::uint16_t>(out, static_cast<std::uint16_t>(e.key.name.size()));
        put<std::uint32_t>(out, e.key.step);
        put<std::uint32_t>(out, e.key.index);
        put<std::uint64_t>(out, e.offset);
        put<std::uint64_t>(out, e.stored_size);
        put<std::uint64_t>(out, e.raw_size);
        put<std::uint64_t>(out, e.hash);
        const auto* name = reinterpret_cast<const std::byte*>(e.key.name.data());
        out.insert(out.end(), name, name + e.key.name.size());
    }
    return out;
}

std::array<std::byte, kChunkHeaderSize> encode_header(const ChunkHeader& h) {
    std::vector<std::byte> out;
    out.insert(out.end(), reinterpret_cast<const std::byte*>(kChunkMagic),
               reinterpret_cast<const std::byte*>(kChunkMagic) + 8);
    put<std::uint32_t>(out, kChunkFormatVersion);
    put<std::uint32_t>(out, 0);
    put<std::uint64_t>(out, h.directory_offset);
    put<std::uint64_t>(out, h.directory_size);
    put<std::uint64_t>(out, h.directory_hash);
    put<std::uint64_t>(out, 0);
    put<std::uint64_t>(out, 0);
    put<std::uint64_t>(out, checksum(out));
    std::array<std::byte, kChunkHeaderSize> a{};
    std::copy(out.begin(), out.end(), a.begin());
    return a;
}

bool known_kind(std::uint16_t k) {
    return k >= 1 && k <= 14;
}

}  // namespace

std::string_view block_kind_name(BlockKind kind) {
    switch (kind) {
        case BlockKind::sorted_ids:
            return "sorted ids";
        case BlockKind::sorted_rows:
            return "sorted rows";
        case BlockKind::presence:
            return "presence";
        case BlockKind::brick_bounds:
            return "brick bounds";
        case BlockKind::brick_counts:
            return "brick counts";
        case BlockKind::column:
            return "column";
        case BlockKind::part_coordinates:
            return "part coordinates";
        case BlockKind::part_node_values:
            return "part node values";
        case BlockKind::part_element_values:
            return "part element values";
        case BlockKind::part_elements:
            return "part elements";
        case BlockKind::id_fences:
            return "id fences";
        case BlockKind::row_ids:
            return "row ids";
        case BlockKind::track_fences:
            return "track fences";
        case BlockKind::tracks:
            return "tracks";
    }
    return "unknown";
}

ChunkHeader parse_header(std::span<const std::byte> bytes) {
    if (bytes.size() < kChunkHeaderSize) {
        throw ValueError(fmt::format("the header needs {} bytes, the file has {}", kChunkHeaderSize,
                                     bytes.size()));
    }
    if (std::memcmp(bytes.data(), kChunkMagic, 8) != 0) {
        throw ValueError("no chunk magic number 'GRANCHNK' at the start: not a Granary chunk");
    }
    const auto version = get<std::uint32_t>(bytes, 8);
    if (version < kOldestChunkFormatVersion || version > kChunkFormatVersion) {
        throw ValueError(fmt::format("chunk format version {}, this reader reads versions {} to {}",
                                     version, kOldestChunkFormatVersion, kChunkFormatVersion));
    }
    if (get<std::uint64_t>(bytes, 56) != checksum(bytes.first(56))) {
        throw ValueError("the header fails its checksum");
    }
    return {get<std::uint64_t>(bytes, 16), get<std::uint64_t>(bytes, 24),
            get<std::uint64_t>(bytes, 32)};
}

std::vector<BlockEntry> parse_directory(std::span<const std::byte> bytes, std::uint64_t data_end) {
    if (bytes.size() < 4) {
        throw ValueError("the directory is shorter than its entry count");
    }
    const auto count = get<std::uint32_t>(bytes, 0);
    if (count > (bytes.size() - 4) / kEntryFixedSize) {
        throw ValueError(
            fmt::format("the directory claims {} entries but holds {} bytes", count, bytes.size()));
    }
    std::vector<BlockEntry> entries;
    entries.reserve(count);
    std::size_t at = 4;
    for (std::uint32_t i = 0; i < count; ++i) {
        if (at + kEntryFixedSize > bytes.size()) {
            throw ValueError(fmt::format("directory entry {} is cut off", i));
        }
        BlockEntry e;
        const auto kind = get<std::uint16_t>(bytes, at);
        const auto codec = get<std::uint8_t>(bytes, at + 2);
        const auto type = get<std::uint8_t>(bytes, at + 3);
        e.components = get<std::uint8_t>(bytes, at + 4);
        const auto name_length = get<std::uint16_t>(bytes, at + 6);
        e.key.step = get<std::uint32_t>(bytes, at + 8);
        e.key.index = get<std::uint32_t>(bytes, at + 12);
        e.offset = get<std::uint64_t>(bytes, at + 16);
        e.stored_size = get<std::uint64_t>(bytes, at + 24);
        e.raw_size = get<std::uint64_t>(bytes, at + 32);
        e.hash = get<std::uint64_t>(bytes, at + 40);
        at += kEntryFixedSize;
        if (!known_kind(kind) || codec > 8 || type > 6 || e.components == 0 ||
            name_length > kMaxNameLength || at + name_length > bytes.size()) {
            throw ValueError(fmt::format("directory entry {} is malformed", i));
        }
        e.key.kind = static_cast<BlockKind>(kind);
        e.codec = static_cast<Codec>(codec);
        e.type = static_cast<ValueType>(type);
        e.key.name.assign(reinterpret_cast<const char*>(bytes.data() + at), name_length);
        at += name_length;
        const auto element = value_size(e.type);
        if (e.offset < kChunkHeaderSize || e.offset > data_end ||
            e.stored_size > data_end - e.offset || e.raw_size % element != 0 ||
            (e.codec == Codec::raw && e.stored_size != e.raw_size) ||
            (e.codec == Codec::constant && e.stored_size != element)) {
            throw ValueError(fmt::format(
                "directory entry {} ({} '{}', step {}, index {}) has impossible sizes: offset "
                "{}, {} stored bytes, {} raw bytes",
                i, block_kind_name(e.key.kind), e.key.name, e.key.step, e.key.index, e.offset,
                e.stored_size, e.raw_size));
        }
        entries.push_back(std::move(e));
    }
    if (at != bytes.size()) {
        throw ValueError(
            fmt::format("{} bytes follow the directory's last entry", bytes.size() - at));
    }
    std::sort(entries.begin(), entries.end(),
              [](const BlockEntry& a, const BlockEntry& b) { return a.key < b.key; });
    for (std::size_t i = 1; i < entries.size(); ++i) {
        if (entries[i].key == entries[i - 1].key) {
            throw ValueError(
                fmt::format("the directory names block {} '{}' (step {}, index {}) twice",
                            block_kind_name(entries[i].key.kind), entries[i].key.name,
                            entries[i].key.step, entries[i].key.index));
        }
    }
    return entries;
}

// ---------------------------------------------------------------------------------------------

// Unbuffered: blocks are large and placed at their offsets; the header is filled in last.
ChunkWriter::ChunkWriter(std::filesystem::path path)
    : path_(std::move(path)), file_(path_, "tmp", 0) {}

ChunkWriter::~ChunkWriter() = default;

void ChunkWriter::add(BlockKey key, ValueType type, std::uint8_t components, std::uint64_t raw_size,
                      const EncodedBlock& block) {
    if (key.name.size() > kMaxNameLength) {
        throw ValueError(fmt::format("block name '{}…' is longer than {} bytes",
                                     key.name.substr(0, 40), kMaxNameLength));
    }
    BlockEntry e;
    e.key = std::move(key);
    e.codec = block.codec;
    e.type = type;
    e.components = components;
    e.offset = offset_;
    const auto stored = block.stored();
    e.stored_size = stored.size();
    e.raw_size = raw_size;
    e.hash = checksum(stored);
    file_.write_at(offset_, stored.data(), stored.size());
    offset_ += stored.size();
    // The disk starts on what is written while the converter goes on, so that the commit's
    // flush finds little left to wait for.
    if (offset_ - written_back_ >= kWritebackBytes) {
        file_.start_writeback();
        written_back_ = offset_;
    }
    raw_bytes_ += raw_size;
    entries_.push_back(std::move(e));
}

void ChunkWriter::add_streamed(
    BlockKey key, ValueType type, std::uint8_t components, std::uint64_t size,
    std::size_t piece_bytes, const std::function<void(std::uint64_t, std::span<std::byte>)>& fill) {
    if (piece_bytes == 0) {
        throw ValueError("add_streamed needs pieces of at least one byte");
    }
    BlockEntry e;
    e.key = std::move(key);
    e.codec = Codec::raw;
    e.type = type;
    e.components = components;
    e.offset = offset_;
    e.stored_size = size;
    e.raw_size = size;
    StreamingChecksum hash;
    std::vector<std::byte> piece(
        static_cast<std::size_t>(std::min<std::uint64_t>(piece_bytes, size)));
    for (std::uint64_t at = 0; at < size;) {
        const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(piece.size(), size - at));
        const std::span<std::byte> part(piece.data(), n);
        fill(at, part);
        hash.update(part);
        file_.write_at(offset_ + at, part.data(), n);
        at += n;
    }
    e.hash = hash.digest();
    offset_ += size;
    raw_bytes_ += size;
    entries_.push_back(std::move(e));
}

ChunkSeal ChunkWriter::finish() {
    const auto directory = encode_directory(entries_);
    ChunkHeader h{offset_, directory.size(), checksum(directory)};
    file_.write_at(offset_, directory.data(), directory.size());
    const auto header = encode_header(h);
    file_.write_at(0, header.data(), header.size());
    // On disk, and under its name, before a manifest can list the chunk.
    file_.commit();
    return {offset_ + directory.size(), h.directory_hash, raw_bytes_};
}

// ---------------------------------------------------------------------------------------------

ChunkReader::ChunkReader(std::filesystem::path path, const ChunkSeal& seal)
    : path_(std::move(path)) {
    const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        throw IoError(fmt::format("cannot open chunk '{}': {}", path_.string(), os_error()));
    }
    // Kept open for whole-block reads; closed here if the constructor throws.
    struct Closer {
        int fd;
        bool keep = false;
        ~Closer() {
            if (!keep) {
                ::close(fd);
            }
        }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        throw IoError(fmt::format("cannot stat chunk '{}': {}", path_.string(), os_error()));
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
    if (size_ != seal.bytes) {
        throw FormatError(
            path_.string(), std::nullopt, std::nullopt,
            fmt::format("the chunk has {} bytes, the manifest lists {} bytes", size_, seal.bytes));
    }
    std::array<std::byte, kChunkHeaderSize> header{};
    read_all(fd, header.data(), header.size(), 0, path_);
    ChunkHeader h;
    try {
        h = parse_header(header);
    } catch (const ValueError& e) {
        throw FormatError(path_.string(), std::nullopt, 0, e.what());
    }
    if (h.directory_offset < kChunkHeaderSize || h.directory_offset > size_ ||
        h.directory_size != size_ - h.directory_offset) {
        throw FormatError(path_.string(), std::nullopt, 16,
                          fmt::format("the directory ({} bytes at {}) does not end the {}-byte "
                                      "file",
                                      h.directory_size, h.directory_offset, size_));
    }
    if (h.directory_hash != seal.directory_hash) {
        throw FormatError(path_.string(), std::nullopt, 32,
                          "the directory checksum is not the one the manifest lists");
    }
    std::vector<std::byte> directory(h.directory_size);
    read_all(fd, directory.data(), directory.size(), h.directory_offset, path_);
    if (checksum(directory) != h.directory_hash) {
        throw FormatError(path_.string(), std::nullopt, h.directory_offset,
                          "the directory fails its checksum");
    }
    try {
        entries_ = parse_directory(directory, h.directory_offset);
    } catch (const ValueError& e) {
        throw FormatError(path_.string(), std::nullopt, h.directory_offset, e.what());
    }
    for (const auto& e : entries_) {
        if (e.key.kind == BlockKind::column) {
            if (std::find(column_names_.begin(), column_names_.end(), e.key.name) ==
                column_names_.end()) {
                column_names_.push_back(e.key.name);
            }
            column_steps_ = std::max(column_steps_, std::uint64_t{e.key.step} + 1);
            column_bricks_ = std::max(column_bricks_, std::uint64_t{e.key.index} + 1);
        }
    }
    // Only as large as the blocks listed make it worth (a damaged directory naming brick 4e9
    // falls back to the binary search); 0 when the product would pass that, before it can wrap.
    const std::uint64_t limit = 4 * std::uint64_t{entries_.size()};
    std::uint64_t cells = column_names_.size();
    for (const std::uint64_t extent : {column_steps_, column_bricks_}) {
        cells = (extent != 0 && cells <= limit / extent) ? cells * extent : 0;
    }
    if (cells > 0) {
        column_table_.assign(cells, nullptr);
        for (const auto& e : entries_) {
            if (e.key.kind == BlockKind::column) {
                const auto name = static_cast<std::size_t>(
                    std::find(column_names_.begin(), column_names_.end(), e.key.name) -
                    column_names_.begin());
                column_table_[(name * column_steps_ + e.key.step) * column_bricks_ + e.key.index] =
                    &e;
            }
        }
    }
    verified_ = std::make_unique<std::atomic<bool>[]>(entries_.size());
    void* map = ::mmap(nullptr, size_, PROT_READ, MAP_SHARED, fd, 0);
    if (map == MAP_FAILED) {
        throw IoError(fmt::format("cannot map chunk '{}': {}", path_.string(), os_error()));
    }
    map_ = static_cast<const std::byte*>(map);
    fd_ = fd;
    closer.keep = true;
}

ChunkReader::~ChunkReader() {
    if (map_ != nullptr) {
        ::munmap(const_cast<std::byte*>(map_), size_);
    }
    if (fd_ >= 0) {
        ::close(fd_);
    }
}

const BlockEntry* ChunkReader::find(const BlockKey& key) const {
    if (key.kind == BlockKind::column && !column_table_.empty()) {
        if (key.step >= column_steps_ || key.index >= column_bricks_) {
            return nullptr;
        }
        for (std::size_t n = 0; n < column_names_.size(); ++n) {
            if (column_names_[n] == key.name) {
                return column_table_[(n * column_steps_ + key.step) * column_bricks_ + key.index];
            }
        }
        return nullptr;
    }
    const auto it =
        std::lower_bound(entries_.begin(), entries_.end(), key,
                         [](const BlockEntry& e, const BlockKey& k) { return e.key < k; });
    return it != entries_.end() && it->key == key ? &*it : nullptr;
}

namespace {

std::string describe(const BlockEntry& entry) {
    return fmt::format("{} block '{}' (step {} of the chunk, index {})",
                       block_kind_name(entry.key.kind), entry.key.name, entry.key.step,
                       entry.key.index);
}

}  // namespace

std::size_t ChunkReader::entry_index(const BlockEntry& entry) const {
    const auto at = static_cast<std::size_t>(&entry - entries_.data());
    if (&entry < entries_.data() || at >= entries_.size()) {
        throw ValueError(
            fmt::format("{} is not an entry of '{}'", describe(entry), path_.string()));
    }
    return at;
}

std::span<const std::byte> ChunkReader::stored_bytes(const BlockEntry& entry) const {
    const auto at = entry_index(entry);
    // parse_directory checked that every block lies before the directory.
    const std::span<const std::byte> stored(map_ + entry.offset, entry.stored_size);
    if (verified_[at].load(std::memory_order_acquire)) {
        return stored;
    }
    if (checksum(stored) != entry.hash) {
        throw FormatError(
            path_.string(), std::nullopt, entry.offset,
            fmt::format("{} fails its checksum: the file is damaged", describe(entry)));
    }
    verified_[at].store(true, std::memory_order_release);
    return stored;
}

void ChunkReader::read(const BlockEntry& entry, std::span<std::byte> out) const {
    if (out.size() != entry.raw_size) {
        throw ValueError(fmt::format("block '{}' holds {} bytes, {} asked for", entry.key.name,
                                     entry.raw_size, out.size()));
    }
    // A whole block is read with pread, not through the mapping: the kernel's copy runs at
    // memory speed where the first touch of mapped pages costs a page fault each (about 2 GB/s
    // in the virtual machine we measured on). A raw block lands in `out` directly.
    const auto at = entry_index(entry);
    if (is_predicted(entry.codec)) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{} is predicted: it decodes only with the step before it",
                                      describe(entry)));
    }
    thread_local std::vector<std::byte> buffer;
    std::span<std::byte> stored = out;
    if (entry.codec != Codec::raw) {
        if (buffer.size() < entry.stored_size) {
            buffer.resize(entry.stored_size);
        }
        stored = std::span(buffer).first(entry.stored_size);
    } else if (entry.stored_size != out.size()) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{}: a raw block of {} bytes, expected {}", describe(entry),
                                      entry.stored_size, out.size()));
    }
    read_checked(entry, at, stored);
    if (entry.codec == Codec::raw) {
        return;
    }
    try {
        decode_block(entry.codec, stored, out, value_size(entry.type), entry.components);
    } catch (const ValueError& e) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{}: {}", describe(entry), e.what()));
    }
}

void ChunkReader::read_checked(const BlockEntry& entry, std::size_t at,
                               std::span<std::byte> stored) const {
    read_all(fd_, stored.data(), stored.size(), entry.offset, path_);
    if (!verified_[at].load(std::memory_order_acquire)) {
        if (checksum(stored) != entry.hash) {
            throw FormatError(
                path_.string(), std::nullopt, entry.offset,
                fmt::format("{} fails its checksum: the file is damaged", describe(entry)));
        }
        verified_[at].store(true, std::memory_order_release);
    }
}

std::span<const std::byte> ChunkReader::read_stored(const BlockEntry& entry,
                                                    std::vector<std::byte>& buffer) const {
    const auto at = entry_index(entry);
    if (buffer.size() < entry.stored_size) {
        buffer.resize(entry.stored_size);
    }
    const auto stored = std::span(buffer).first(entry.stored_size);
    read_checked(entry, at, stored);
    return stored;
}

PredictedHeader ChunkReader::predicted_header_of(const BlockEntry& entry,
                                                 std::span<const std::byte> stored) const {
    try {
        return predicted_header(stored);
    } catch (const ValueError& e) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{}: {}", describe(entry), e.what()));
    }
}

void ChunkReader::read_predicted(const BlockEntry& entry, std::span<const std::byte> stored,
                                 const Prediction& prediction, std::span<float> out) const {
    if (out.size_bytes() != entry.raw_size || entry.type != ValueType::float32 ||
        !is_predicted(entry.codec)) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{} is not a predicted float32 block of {} bytes",
                                      describe(entry), out.size_bytes()));
    }
    try {
        decode_predicted(entry.codec, stored, entry.components, prediction, out);
    } catch (const ValueError& e) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{}: {}", describe(entry), e.what()));
    }
}

void ChunkReader::read_range(const BlockEntry& entry, std::uint64_t offset,
                             std::span<std::byte> out) const {
    (void)entry_index(entry);
    if (offset > entry.stored_size || out.size() > entry.stored_size - offset) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{}: bytes {} to {} asked for, it holds {}", describe(entry),
                                      offset, offset + out.size(), entry.stored_size));
    }
    read_all(fd_, out.data(), out.size(), entry.offset + offset, path_);
}

void ChunkReader::read_prefix(const BlockEntry& entry, std::span<std::byte> out) const {
    const auto stored = stored_bytes(entry);
    try {
        decode_block_prefix(entry.codec, stored, out, entry.raw_size, value_size(entry.type),
                            entry.components);
    } catch (const ValueError& e) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{}: {}", describe(entry), e.what()));
    }
}

void ChunkReader::read_rows(const BlockEntry& entry, std::span<std::byte> out,
                            std::span<const std::uint32_t> rows) const {
    const auto stored = stored_bytes(entry);
    try {
        decode_block_rows(entry.codec, stored, out, entry.raw_size, value_size(entry.type),
                          entry.components, rows);
    } catch (const ValueError& e) {
        throw FormatError(path_.string(), std::nullopt, entry.offset,
                          fmt::format("{}: {}", describe(entry), e.what()));
    }
}

}  // namespace granary::store
