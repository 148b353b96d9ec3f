// libFuzzer target: any bytes given as a chunk file (header, blocks, directory) are either
// refused with a granary::Error or read; nothing crashes, leaks or reads out of bounds.
//
// The bytes go three ways: to parse_header / parse_directory as they are; then, with every
// checksum made to match (header, directory, each block), so that mutations get past the
// checksums to the directory parser and the block decoders, written as a file and opened with
// ChunkReader under the seal of its own header, every block read; and last, wrapped in a
// one-chunk store whose manifest is derived from the directory, checked with verify_store (which
// must report, never throw) and read with Store (read_step, boxes, trajectories, IDs).
#include <tbb/global_control.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "formats/store/chunk_file.h"
#include "formats/store/manifest.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_verify.h"
#include "formats/store/store_writer.h"

namespace {

namespace fs = std::filesystem;
namespace st = granary::store;

// A sealed chunk may claim blocks of any size (its seal comes from a manifest the reader
// trusts); the fuzzer reads only those a real chunk could hold, to stay within its memory.
constexpr std::uint64_t kMaxBlock = std::uint64_t{1} << 24;
constexpr std::uint64_t kMaxBlocks = std::uint64_t{1} << 26;
constexpr std::size_t kEntryFixedSize = 48;

template <typename T>
T get(const std::vector<std::byte>& b, std::size_t at) {
    T v{};
    std::memcpy(&v, b.data() + at, sizeof(T));
    return v;
}

template <typename T>
void put(std::vector<std::byte>& b, std::size_t at, T v) {
    std::memcpy(b.data() + at, &v, sizeof(T));
}

// The same bytes with the block hashes, the directory hash and the header checksum that match.
std::vector<std::byte> with_checksums(std::span<const std::byte> in) {
    std::vector<std::byte> b(in.begin(), in.end());
    if (b.size() < st::kChunkHeaderSize) {
        return b;
    }
    const auto offset = get<std::uint64_t>(b, 16);
    const auto size = get<std::uint64_t>(b, 24);
    if (offset >= st::kChunkHeaderSize && offset <= b.size() && size <= b.size() - offset &&
        size >= 4) {
        const auto count = get<std::uint32_t>(b, offset);
        std::uint64_t at = offset + 4;
        const std::uint64_t end = offset + size;
        for (std::uint32_t i = 0; i < count && at + kEntryFixedSize <= end; ++i) {
            const auto name_length = get<std::uint16_t>(b, at + 6);
            const auto block = get<std::uint64_t>(b, at + 16);
            const auto stored = get<std::uint64_t>(b, at + 24);
            if (block <= b.size() && stored <= b.size() - block) {
                put<std::uint64_t>(
                    b, at + 40, st::checksum(std::span<const std::byte>(b).subspan(block, stored)));
            }
            at += kEntryFixedSize + name_length;
        }
        put<std::uint64_t>(b, 32,
                           st::checksum(std::span<const std::byte>(b).subspan(offset, size)));
    }
    put<std::uint64_t>(b, 56, st::checksum(std::span<const std::byte>(b).first(56)));
    return b;
}

void parse_as_is(std::span<const std::byte> in) {
    try {
        const auto h = st::parse_header(in);
        if (h.directory_offset <= in.size() && h.directory_size <= in.size() - h.directory_offset) {
            (void)st::parse_directory(in.subspan(h.directory_offset, h.directory_size),
                                      h.directory_offset);
        }
    } catch (const granary::Error&) {
    }
    try {
        (void)st::parse_directory(in, in.size());
    } catch (const granary::Error&) {
    }
}

void write_file(const fs::path& path, const std::vector<std::byte>& bytes) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) {
        std::abort();
    }
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) {
        std::abort();
    }
    std::fclose(f);
}

// A manifest for a store made of this one chunk, from what its directory holds; nullopt when
// the directory does not describe particles (no position column, no ID index).
std::optional<st::Manifest> manifest_for(const st::ChunkReader& r, const st::ChunkSeal& seal) {
    st::Manifest m;
    m.generator = "fuzz";
    m.source = {"/nonexistent.case", "ensight gold", "c binary"};
    m.attributes.push_back(
        {"position", st::ValueType::float32, 3, st::Codec::shuffle_zstd, {}, {}});
    std::uint64_t rows = 0;
    std::uint32_t steps = 0;
    std::uint64_t brick_rows = 0;
    std::map<std::uint32_t, std::uint64_t> particles;
    for (const auto& e : r.entries()) {
        const auto& k = e.key;
        if (k.kind == st::BlockKind::sorted_ids) {
            rows += e.values();
        }
        if (k.kind == st::BlockKind::column) {
            if (k.name == "position" && k.index == 0 && e.components == 3) {
                brick_rows = e.raw_size / 12;
            }
            if (m.attribute(k.name) == nullptr && e.components <= 16) {
                m.attributes.push_back({k.name,
                                        st::ValueType::float32,
                                        e.components,
                                        st::Codec::shuffle_zstd,
                                        {},
                                        {}});
            }
        }
        if (k.kind == st::BlockKind::column || k.kind == st::BlockKind::brick_counts) {
            steps = std::max(steps, k.step + 1);
        }
        if (k.kind == st::BlockKind::brick_counts && e.raw_size % 4 == 0) {
            try {
                std::uint64_t n = 0;
                for (const auto c : r.read_values<std::uint32_t>(e)) {
                    n += c;
                }
                particles[k.step] = n;
            } catch (const granary::Error&) {
            }
        }
    }
    if (brick_rows == 0 || brick_rows > (1u << 24) || steps == 0 || steps > 64 ||
        rows >= (std::uint64_t{1} << 32)) {
        return std::nullopt;
    }
    m.brick_rows = static_cast<std::uint32_t>(brick_rows);
    m.steps_per_chunk = steps;
    m.ids.min = 0;
    m.ids.max = ~std::uint64_t{0};
    st::ChunkInfo c;
    c.file = st::chunk_file_name(0);
    c.steps = steps;
    c.rows = rows;
    c.seal = seal;
    m.chunks.push_back(c);
    for (std::uint32_t s = 0; s < steps; ++s) {
        st::StepInfo info;
        info.time = s;
        info.chunk = 0;
        info.index = s;
        info.particles = std::min<std::uint64_t>(rows, particles.count(s) ? particles[s] : rows);
        m.steps.push_back(info);
    }
    return m;
}

void read_store(const fs::path& folder) {
    const auto store = st::Store::open(folder);
    try {
        const auto report = st::verify_store(store);
        for (const auto& p : report.problems) {
            (void)st::describe(p);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "verify_store threw instead of reporting: %s\n", e.what());
        std::abort();
    }
    for (std::size_t s = 0; s < store.step_count(); ++s) {
        try {
            (void)store.read_step(s);
        } catch (const granary::Error&) {
        }
        try {
            (void)store.read_step(s, {}, st::Box{-0.5, -0.5, -0.5, 0.5, 0.5, 0.5});
        } catch (const granary::Error&) {
        }
    }
    try {
        const auto ids = store.particle_ids(0, store.step_count() - 1);
        const std::vector<std::uint64_t> some(ids.begin(),
                                              ids.begin() + std::min<std::size_t>(ids.size(), 9));
        (void)store.read_trajectories(some, 0, store.step_count() - 1, {});
    } catch (const granary::Error&) {
    }
}

// The folder the inputs are written to, removed when the fuzzer exits.
struct ScratchStore {
    fs::path folder =
        fs::temp_directory_path() / ("granary-chunk-fuzz-" + std::to_string(::getpid()));
    ScratchStore() { fs::create_directories(folder / "chunks"); }
    ~ScratchStore() {
        std::error_code ignored;
        fs::remove_all(folder, ignored);
    }
    ScratchStore(const ScratchStore&) = delete;
    ScratchStore& operator=(const ScratchStore&) = delete;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // One thread: coverage and crashes belong to the input, and no pool hand-offs per block.
    static const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    const std::span<const std::byte> in(reinterpret_cast<const std::byte*>(data), size);
    parse_as_is(in);

    static const ScratchStore scratch;
    const auto& folder = scratch.folder;
    const auto bytes = with_checksums(in);
    const auto path = folder / st::chunk_file_name(0);
    write_file(path, bytes);
    st::ChunkSeal seal;
    seal.bytes = bytes.size();
    seal.directory_hash = bytes.size() >= 40 ? get<std::uint64_t>(bytes, 32) : 0;
    std::optional<st::Manifest> manifest;
    try {
        const st::ChunkReader r(path, seal);
        std::uint64_t total = 0;
        bool small = true;
        for (const auto& e : r.entries()) {
            if (r.find(e.key) != &e) {
                std::fprintf(stderr, "find() does not return the directory's own entry\n");
                std::abort();
            }
            total += e.raw_size;
            if (e.raw_size > kMaxBlock) {
                small = false;
                continue;
            }
            std::vector<std::byte> out(e.raw_size);
            try {
                r.read(e, out);
            } catch (const granary::Error&) {
            }
        }
        seal.raw_bytes = total;
        if (small && total <= kMaxBlocks) {
            manifest = manifest_for(r, seal);
        }
    } catch (const granary::Error&) {
    }
    std::string text;
    try {
        text = manifest ? st::manifest_to_json(*manifest) : std::string();
    } catch (const granary::ValueError&) {
        // Block names that are not UTF-8 make no manifest (an EnSight name could, too).
    }
    if (!text.empty()) {
        FILE* f = std::fopen((folder / st::kManifestName).c_str(), "wb");
        if (f == nullptr) {
            std::abort();
        }
        std::fwrite(text.data(), 1, text.size(), f);
        std::fclose(f);
        try {
            read_store(folder);
        } catch (const granary::Error&) {
        }
    }
    return 0;
}
