// The store's building blocks: codecs round-trip exactly and fall back where they do not pay;
// chunk files name the file, offset and block of any damage; manifests parse back to what was
// written and name the JSON path of what is wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <random>

#include "core/error.h"
#include "formats/store/block_codec.h"
#include "formats/store/chunk_file.h"
#include "formats/store/manifest.h"
#include "tests/support/scratch.h"

namespace granary::store {
namespace {

using ::testing::HasSubstr;

template <typename T>
std::vector<T> round_trip(const std::vector<T>& values, Codec preferred, Codec* used = nullptr) {
    const auto raw = std::as_bytes(std::span<const T>(values));
    const auto encoded = encode_block(raw, sizeof(T), preferred);
    if (used != nullptr) {
        *used = encoded.codec;
    }
    std::vector<T> out(values.size());
    decode_block(encoded.codec, encoded.stored(), std::as_writable_bytes(std::span<T>(out)),
                 sizeof(T));
    return out;
}

TEST(BlockCodec, FloatsRoundTripBitExactAndSmoothOnesCompress) {
    std::vector<float> v(30000);
    for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = 0.25f + 1e-4f * static_cast<float>(i % 977);  // shared sign/exponent bytes
    }
    v[17] = std::numeric_limits<float>::quiet_NaN();
    v[18] = -0.0f;
    Codec used = Codec::raw;
    const auto back = round_trip(v, Codec::shuffle_zstd, &used);
    EXPECT_EQ(used, Codec::shuffle_zstd);
    EXPECT_EQ(std::memcmp(back.data(), v.data(), v.size() * 4), 0);
}

TEST(BlockCodec, SortedIdsTakeTheDeltaCodecAndRandomBytesStayRaw) {
    std::vector<std::uint64_t> ids(10000);
    for (std::size_t i = 0; i < ids.size(); ++i) {
        ids[i] = 1000000007ull + 3 * i + (i % 7);
    }
    Codec used = Codec::raw;
    EXPECT_EQ(round_trip(ids, Codec::delta_shuffle_zstd, &used), ids);
    EXPECT_EQ(used, Codec::delta_shuffle_zstd);
    const auto encoded = encode_block(std::as_bytes(std::span<const std::uint64_t>(ids)), 8,
                                      Codec::delta_shuffle_zstd);
    EXPECT_LT(encoded.bytes.size(), ids.size() * 8 / 10);  // over 10x smaller

    std::mt19937 rng(5);
    std::vector<std::uint32_t> noise(5000);
    for (auto& x : noise) {
        x = static_cast<std::uint32_t>(rng());
    }
    EXPECT_EQ(round_trip(noise, Codec::shuffle_zstd, &used), noise);
    EXPECT_EQ(used, Codec::raw);  // zstd cannot save 10 % on noise: kept row-addressable
}

TEST(BlockCodec, EqualValuesAreStoredOnce) {
    const std::vector<float> radius(4096, 0.003f);
    const auto encoded =
        encode_block(std::as_bytes(std::span<const float>(radius)), 4, Codec::shuffle_zstd);
    EXPECT_EQ(encoded.codec, Codec::constant);
    EXPECT_EQ(encoded.bytes.size(), 4u);
    EXPECT_EQ(round_trip(radius, Codec::shuffle_zstd), radius);
}

TEST(BlockCodec, LongRunsOfEqualTuplesTakeTheRunsCodecAndDamagedRunsAreRefused) {
    // A spin (w, 0, 0) that is zero for most particles and 0.5 rad/s for runs of them.
    std::vector<float> spin(3 * 4096, 0.0f);
    for (std::size_t r = 1000; r < 1700; ++r) {
        spin[3 * r] = 0.5f;
    }
    const auto raw = std::as_bytes(std::span<const float>(spin));
    const auto encoded = encode_block(raw, 4, Codec::lz4, 1, 3);
    ASSERT_EQ(encoded.codec, Codec::runs);
    EXPECT_EQ(encoded.bytes.size(), 3u * (4 + 12));  // zeros, 0.5, zeros
    std::vector<float> out(spin.size());
    decode_block(encoded.codec, encoded.stored(), std::as_writable_bytes(std::span<float>(out)), 4,
                 3);
    EXPECT_EQ(std::memcmp(out.data(), spin.data(), spin.size() * 4), 0);
    // Counts that overrun the block, or stop short of it, never decode.
    auto bad = encoded.bytes;
    bad[0] = std::byte{0xff};
    EXPECT_THROW(
        decode_block(Codec::runs, bad, std::as_writable_bytes(std::span<float>(out)), 4, 3),
        ValueError);
    bad = encoded.bytes;
    bad.resize(2 * (4 + 12));
    EXPECT_THROW(
        decode_block(Codec::runs, bad, std::as_writable_bytes(std::span<float>(out)), 4, 3),
        ValueError);
    // Values that change every few rows are not worth runs: LZ4 or raw instead.
    std::vector<float> material(4096);
    for (std::size_t i = 0; i < material.size(); ++i) {
        material[i] = static_cast<float>((i / 3) % 2);
    }
    const auto m = encode_block(std::as_bytes(std::span<const float>(material)), 4, Codec::lz4);
    EXPECT_NE(m.codec, Codec::runs);
    std::vector<float> mout(material.size());
    decode_block(m.codec, m.bytes, std::as_writable_bytes(std::span<float>(mout)), 4);
    EXPECT_EQ(mout, material);
}

TEST(BlockCodec, APrefixDecodesToTheFirstValuesOfTheBlockWithEveryCodec) {
    // Positions on a lattice (LZ4 pays), a spin in long runs, a constant, noise (raw), and a
    // smooth ramp for zstd.
    std::vector<float> lattice(3 * 4096), spin(3 * 4096, 0.0f), constant(4096, 0.003f), noise(4096),
        ramp(4096);
    std::mt19937 rng(3);
    for (std::size_t i = 0; i < 4096; ++i) {
        for (std::size_t a = 0; a < 3; ++a) {
            lattice[3 * i + a] = 0.006f * static_cast<float>((i >> (4 * a)) & 15);
        }
        spin[3 * i] = i >= 2000 && i < 2100 ? 0.5f : 0.0f;
        noise[i] = std::bit_cast<float>(static_cast<std::uint32_t>(rng()) & 0x3fffffffu);
        ramp[i] = 0.25f + 1e-4f * static_cast<float>(i % 977);
    }
    struct Case {
        const std::vector<float>* values;
        std::size_t components;
        Codec preferred;
        Codec expected;
    };
    const Case cases[] = {{&lattice, 3, Codec::lz4, Codec::lz4},
                          {&spin, 3, Codec::lz4, Codec::runs},
                          {&constant, 1, Codec::lz4, Codec::constant},
                          {&noise, 1, Codec::lz4, Codec::raw},
                          {&ramp, 1, Codec::shuffle_zstd, Codec::shuffle_zstd}};
    for (const auto& c : cases) {
        const auto raw = std::as_bytes(std::span<const float>(*c.values));
        const auto encoded = encode_block(raw, 4, c.preferred, 1, c.components);
        ASSERT_EQ(encoded.codec, c.expected) << codec_name(c.expected);
        for (const std::size_t rows : {1u, 7u, 2050u, 4096u}) {
            std::vector<float> out(rows * c.components, -1.0f);
            decode_block_prefix(encoded.codec, encoded.stored(),
                                std::as_writable_bytes(std::span<float>(out)), raw.size(), 4,
                                c.components);
            EXPECT_EQ(std::memcmp(out.data(), c.values->data(), out.size() * 4), 0)
                << codec_name(c.expected) << ", " << rows << " rows";
        }
    }
    // Chosen rows only: every codec writes those tuples where they belong.
    for (const auto& c : cases) {
        const auto raw = std::as_bytes(std::span<const float>(*c.values));
        const auto encoded = encode_block(raw, 4, c.preferred, 1, c.components);
        const std::vector<std::uint32_t> rows = {0, 3, 1999, 2000, 2099, 2100, 4095};
        std::vector<float> out(c.values->size(), -1.0f);
        decode_block_rows(encoded.codec, encoded.stored(),
                          std::as_writable_bytes(std::span<float>(out)), raw.size(), 4,
                          c.components, rows);
        for (const auto r : rows) {
            for (std::size_t k = 0; k < c.components; ++k) {
                EXPECT_EQ(out[r * c.components + k], (*c.values)[r * c.components + k])
                    << codec_name(c.expected) << ", row " << r;
            }
        }
        if (c.expected == Codec::raw || c.expected == Codec::runs) {
            EXPECT_EQ(out[c.components], -1.0f) << "row 1 was not asked for";
        }
    }
    std::vector<float> out(5);  // not whole tuples of 3
    EXPECT_THROW(decode_block_prefix(Codec::raw, std::as_bytes(std::span<const float>(lattice)),
                                     std::as_writable_bytes(std::span<float>(out)),
                                     lattice.size() * 4, 4, 3),
                 ValueError);
}

TEST(BlockCodec, DamagedBytesNeverDecodeSilentlyShort) {
    std::vector<float> v(5000);
    for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = static_cast<float>(i % 13);
    }
    auto encoded = encode_block(std::as_bytes(std::span<const float>(v)), 4, Codec::shuffle_zstd);
    ASSERT_EQ(encoded.codec, Codec::shuffle_zstd);
    encoded.bytes.resize(encoded.bytes.size() / 2);
    std::vector<float> out(v.size());
    EXPECT_THROW(decode_block(encoded.codec, encoded.stored(),
                              std::as_writable_bytes(std::span<float>(out)), 4),
                 ValueError);
    EXPECT_THROW(encode_block(std::as_bytes(std::span<const float>(v)).first(7), 4, Codec::raw),
                 ValueError);
}

TEST(ChunkFile, BlocksReadBackAndAFlippedByteIsNamedWithFileOffsetAndBlock) {
    const auto dir = testing::scratch_path("chunk");
    std::filesystem::create_directories(dir);
    const auto path = dir / "c.gch";
    std::vector<float> xyz(3 * 1000);
    for (std::size_t i = 0; i < xyz.size(); ++i) {
        xyz[i] = 0.001f * static_cast<float>(i);
    }
    const std::vector<std::uint64_t> ids = {5, 9, 12};
    ChunkSeal seal;
    {
        ChunkWriter w(path);
        w.add_values<float>({BlockKind::column, 2, 0, "position"}, ValueType::float32, 3, xyz,
                            Codec::shuffle_zstd);
        w.add_values<std::uint64_t>({BlockKind::sorted_ids, 0, 0, ""}, ValueType::uint64, 1, ids,
                                    Codec::raw);
        seal = w.finish();
    }
    EXPECT_EQ(seal.bytes, std::filesystem::file_size(path));
    EXPECT_EQ(seal.raw_bytes, xyz.size() * 4 + ids.size() * 8);
    const BlockEntry* position = nullptr;
    {
        const ChunkReader r(path, seal);
        position = r.find({BlockKind::column, 2, 0, "position"});
        ASSERT_NE(position, nullptr);
        EXPECT_EQ(r.read_values<float>(*position), xyz);
        EXPECT_EQ(r.read_values<std::uint64_t>(*r.find({BlockKind::sorted_ids, 0, 0, ""})), ids);
        EXPECT_EQ(r.find({BlockKind::column, 1, 0, "position"}), nullptr);
    }
    // Flip one byte inside the position block.
    std::uint64_t offset = 0;
    {
        const ChunkReader r(path, seal);
        offset = r.find({BlockKind::column, 2, 0, "position"})->offset;
    }
    {
        std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
        f.seekg(static_cast<std::streamoff>(offset + 5));
        char c = 0;
        f.read(&c, 1);
        c = static_cast<char>(c ^ 0x10);
        f.seekp(static_cast<std::streamoff>(offset + 5));
        f.write(&c, 1);
    }
    const ChunkReader r(path, seal);
    try {
        (void)r.read_values<float>(*r.find({BlockKind::column, 2, 0, "position"}));
        FAIL() << "a damaged block was decoded";
    } catch (const FormatError& e) {
        EXPECT_THAT(e.what(), HasSubstr("c.gch"));
        EXPECT_THAT(e.what(), HasSubstr(std::to_string(offset)));
        EXPECT_THAT(e.what(), HasSubstr("column block 'position' (step 2"));
        EXPECT_THAT(e.what(), HasSubstr("checksum"));
    }
    // The undamaged block still reads.
    EXPECT_EQ(r.read_values<std::uint64_t>(*r.find({BlockKind::sorted_ids, 0, 0, ""})), ids);
    // A seal that is not this file's is refused before anything is read.
    ChunkSeal other = seal;
    other.directory_hash ^= 1;
    EXPECT_THROW(ChunkReader(path, other), FormatError);
    other = seal;
    other.bytes += 1;
    EXPECT_THROW(ChunkReader(path, other), FormatError);
}

TEST(ChunkFile, MalformedDirectoriesAndHeadersAreRefused) {
    EXPECT_THROW(parse_header(std::vector<std::byte>(10)), ValueError);
    EXPECT_THROW(parse_header(std::vector<std::byte>(64)), ValueError);  // no magic
    std::vector<std::byte> dir(4);
    const std::uint32_t huge = 1u << 30;
    std::memcpy(dir.data(), &huge, 4);
    EXPECT_THROW(parse_directory(dir, 1000), ValueError);
}

Manifest sample_manifest() {
    Manifest m;
    m.generator = "granary test";
    m.source = {"/runs/a.case", "ensight gold", "c binary"};
    m.attributes = {{"position", ValueType::float32, 3, Codec::shuffle_zstd, {0, 1, 2}, {3, 4, 5}},
                    {"radius", ValueType::float32, 1, Codec::shuffle_zstd, {0.001}, {0.002}}};
    m.part_variables = {{"gas_velocity", 3, false}};
    ChunkInfo c;
    c.file = "chunks/c000000.gch";
    c.steps = 2;
    c.rows = 10;
    c.seal = {1234, 0xfedcba9876543210ull, 5678};
    m.chunks = {c};
    m.topologies = {{0, 0, {{3, "wall", 4, {{"quad4", 1}}}}}};
    m.steps = {{0.0, 10, 0, 0, std::array<double, 6>{0, 0, 0, 1, 1, 1}, 0},
               {0.5, 0, 0, 1, std::nullopt, 0}};
    m.ids.min = 1;
    m.ids.max = 10;
    return m;
}

TEST(Manifest, RoundTripsThroughJson) {
    const auto m = sample_manifest();
    const auto back = manifest_from_json(manifest_to_json(m), "manifest.json");
    EXPECT_EQ(back.chunks.at(0).seal.directory_hash, 0xfedcba9876543210ull);
    EXPECT_EQ(back.steps.size(), 2u);
    EXPECT_FALSE(back.steps[1].bounds);
    EXPECT_EQ(back.steps[0].bounds->at(3), 1.0);
    EXPECT_EQ(back.attributes[1].name, "radius");
    EXPECT_EQ(back.attributes[1].max, std::vector<double>{0.002});
    EXPECT_EQ(back.topologies.at(0).parts.at(0).elements.at(0).type, "quad4");
    EXPECT_EQ(back.part_variables.at(0).components, 3);
    EXPECT_EQ(manifest_to_json(back), manifest_to_json(m));
}

TEST(Manifest, NamesTheJsonPathOfWhatIsWrong) {
    auto text = manifest_to_json(sample_manifest());
    auto broken = text;
    broken.replace(broken.find("\"particles\": 10"), 15, "\"particles\": -3");
    try {
        (void)manifest_from_json(broken, "s/manifest.json");
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_THAT(e.what(), HasSubstr("s/manifest.json"));
        EXPECT_THAT(e.what(), HasSubstr("/steps/0/particles"));
    }
    broken = text;
    broken.replace(broken.find("\"chunk\": 0,\n      \"index\": 1"), 10, "\"chunk\": 7");
    EXPECT_THROW((void)manifest_from_json(broken, "m"), FormatError);
    EXPECT_THROW((void)manifest_from_json("{\"format\": 3", "m"), FormatError);
    broken = text;
    broken.replace(broken.find("chunks/c000000.gch"), 18, "../../etc/passwd00");
    EXPECT_THROW((void)manifest_from_json(broken, "m"), FormatError);
}

}  // namespace
}  // namespace granary::store
