// Damage to a converted store is caught and named: a flipped byte in a column block (the chunk
// file, the step and the column), a truncated or deleted chunk, a corrupt manifest (its JSON
// path), a flipped byte in a chunk's directory; every step the damage does not touch still reads
// bit-exact as the EnSight reader reads the run, and verify_store reports exactly the damage.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "converters/ensight_to_store.h"
#include "core/error.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/chunk_file.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_verify.h"
#include "tests/support/file_damage.h"
#include "tests/support/scratch.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

namespace granary::store {
namespace {

namespace fs = std::filesystem;
using testing::flip_byte;
using ::testing::HasSubstr;

constexpr int kSteps = 8;
constexpr std::uint32_t kStepsPerChunk = 2;

struct Converted {
    fs::path case_file;
    fs::path store;
};

// The ribbon blender (moving ribbons, four particle variables), 8 steps in chunks of 2 and
// bricks of 512 rows, so that every chunk has several bricks per column.
Converted convert_sample(const std::string& case_name = "ribbon-blender") {
    const auto run_dir = testing::scratch_path("run");
    fs::remove_all(run_dir);
    fs::create_directories(run_dir);
    const auto c = generate::make_case(case_name, {1800, 1});
    generate::RunOptions o;
    o.steps = kSteps;
    o.shuffle = true;
    o.progress = false;
    const auto summary = generate::write_run(*c, run_dir, o);
    Converted out{run_dir / summary.case_file, testing::scratch_path("run.granary")};
    fs::remove_all(out.store);
    convert::ConvertOptions options;
    options.progress = false;
    options.store.steps_per_chunk = kStepsPerChunk;
    options.store.brick_rows = 512;
    (void)convert::convert_ensight(out.case_file, out.store, options);
    return out;
}

// Bit for bit: NaNs and signed zeros too.
bool same_bits(const float* a, const float* b, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        if (std::bit_cast<std::uint32_t>(a[i]) != std::bit_cast<std::uint32_t>(b[i])) {
            return false;
        }
    }
    return true;
}

// Every value of `step` as read from the store equals, bit for bit, the value the EnSight
// reader gives the particle with the same ID.
void expect_bit_exact(const Store& store, const ensight::EnsightRun& run, std::size_t step,
                      const std::vector<std::string>& attributes = {}) {
    const auto p = store.read_step(step, attributes);
    const auto d = run.load(step);
    ASSERT_TRUE(d.particles);
    ASSERT_EQ(p.count(), d.particles->count()) << "step " << step;
    std::map<std::uint64_t, std::size_t> row_of;
    for (std::size_t i = 0; i < d.particles->count(); ++i) {
        row_of[static_cast<std::uint64_t>(d.particles->ids[i])] = i;
    }
    const auto names = store.attribute_names(attributes);
    ASSERT_EQ(p.attributes.size(), names.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < p.count(); ++i) {
        const auto it = row_of.find(p.ids[i]);
        if (it == row_of.end()) {
            ++differing;
            continue;
        }
        const auto r = it->second;
        bool same = same_bits(&p.position[3 * i], &d.particles->xyz[3 * r], 3);
        for (std::size_t a = 0; a < names.size(); ++a) {
            const auto v = std::find_if(d.variables.begin(), d.variables.end(),
                                        [&](const auto& x) { return x.name == names[a]; });
            ASSERT_NE(v, d.variables.end()) << names[a];
            const auto nc = static_cast<std::size_t>(v->components);
            same = same && same_bits(&p.attributes[a][nc * i], &v->particle_values[nc * r], nc);
        }
        differing += same ? 0 : 1;
    }
    EXPECT_EQ(differing, 0u) << "step " << step << ": particles that differ from the EnSight run";
}

std::string text_of(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// The message of what `body` throws as E, with its context.
template <typename E, typename Body>
std::string thrown(Body&& body) {
    try {
        body();
    } catch (const E& e) {
        return e.full_message();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw another type: " << e.what();
        return {};
    }
    ADD_FAILURE() << "nothing thrown";
    return {};
}

TEST(StoreCorruption, AFlippedColumnByteNamesChunkStepAndColumnAndSparesEveryOtherStep) {
    const auto sample = convert_sample();
    const auto run = ensight::EnsightRun::open(sample.case_file);
    {
        // Intact to begin with: every block checked, every step whole.
        const auto store = Store::open(sample.store);
        const auto report = verify_store(store);
        EXPECT_TRUE(report.intact());
        EXPECT_EQ(report.steps_intact, static_cast<std::size_t>(kSteps));
        std::size_t blocks = 0;
        std::uint64_t bytes = 0;
        for (const auto& c : store.manifest().chunks) {
            const ChunkReader r(sample.store / c.file, c.seal);
            for (const auto& e : r.entries()) {
                ++blocks;
                bytes += e.stored_size;
            }
        }
        EXPECT_EQ(report.blocks_checked, blocks);
        EXPECT_EQ(report.bytes_checked, bytes);
    }
    // Step 3 is the second step of chunk 1: damage its velocity in brick 1.
    const std::size_t step = 3;
    const auto store = Store::open(sample.store);
    const auto& info = store.manifest().chunks.at(1);
    ASSERT_EQ(store.manifest().steps[step].chunk, 1u);
    ASSERT_EQ(store.manifest().steps[step].index, 1u);
    ASSERT_GT(info.rows, 512u);
    const auto chunk_path = sample.store / info.file;
    std::uint64_t block_offset = 0;
    {
        const ChunkReader r(chunk_path, info.seal);
        const auto* e = r.find({BlockKind::column, 1, 1, "velocity"});
        ASSERT_NE(e, nullptr);
        ASSERT_GT(e->stored_size, 8u);
        block_offset = e->offset;
        flip_byte(chunk_path, e->offset + e->stored_size / 2);
    }

    const auto message = thrown<FormatError>([&] { (void)store.read_step(step); });
    EXPECT_THAT(message, HasSubstr("chunks/c000001.gch"));
    EXPECT_THAT(message, HasSubstr(fmt::format("reading step {} ", step)));
    EXPECT_THAT(message, HasSubstr("column block 'velocity'"));
    EXPECT_THAT(message, HasSubstr("checksum"));
    // The step's positions are predicted with its velocity (docs/store-format.md §Predicted
    // blocks), so they cannot be read either; every other step is intact (step 3 is the last of
    // its chunk: no later step is predicted from it).
    EXPECT_THAT(thrown<FormatError>([&] { (void)store.read_step(step, {"radius"}); }),
                HasSubstr("column block 'velocity'"));
    for (std::size_t s = 0; s < static_cast<std::size_t>(kSteps); ++s) {
        if (s != step) {
            expect_bit_exact(store, run, s);
        }
    }
    const auto report = verify_store(store);
    ASSERT_EQ(report.problems.size(), 2u);
    EXPECT_EQ(report.problems_found, 2u);
    std::map<std::string, VerifyProblem> by_block;
    for (const auto& p : report.problems) {
        EXPECT_EQ(p.file, "chunks/c000001.gch");
        EXPECT_EQ(p.step, std::optional<std::size_t>(step));
        by_block[p.block] = p;
    }
    ASSERT_EQ(by_block.count("column 'velocity' brick 1"), 1u);
    ASSERT_EQ(by_block.count("column 'position' brick 1"), 1u);
    const auto& p = by_block["column 'velocity' brick 1"];
    EXPECT_THAT(p.reason, HasSubstr("checksum"));
    EXPECT_THAT(p.reason, HasSubstr(fmt::format("byte {}", block_offset)));
    EXPECT_THAT(by_block["column 'position' brick 1"].reason, HasSubstr("column block 'velocity'"));
    EXPECT_EQ(report.steps_intact, static_cast<std::size_t>(kSteps - 1));
}

// A block is hashed the first time an open store reads it (as a file system verifies data on
// its way from the disk); damage done afterwards, while the store is open, is found by
// verify_store, which hashes every block again, and by the next Store::open.
TEST(StoreCorruption, DamageAfterABlockWasReadIsFoundByVerifyAndByTheNextOpen) {
    const auto sample = convert_sample();
    const auto store = Store::open(sample.store);
    (void)store.read_step(3);  // hashes the blocks of step 3
    const auto& info = store.manifest().chunks.at(1);
    {
        const ChunkReader r(sample.store / info.file, info.seal);
        const auto* e = r.find({BlockKind::column, 1, 1, "velocity"});
        ASSERT_NE(e, nullptr);
        flip_byte(sample.store / info.file, e->offset + e->stored_size / 2);
    }
    const auto report = verify_store(store);
    ASSERT_EQ(report.problems.size(), 2u);  // the velocity, and the positions predicted with it
    EXPECT_THAT(report.problems[0].reason + report.problems[1].reason,
                HasSubstr("column block 'velocity'"));
    const auto fresh = Store::open(sample.store);
    const auto message = thrown<FormatError>([&] { (void)fresh.read_step(3); });
    EXPECT_THAT(message, HasSubstr("column block 'velocity'"));
    EXPECT_THAT(message, HasSubstr("checksum"));
}

TEST(StoreCorruption, ATruncatedChunkIsNamedWithTheSizeTheManifestLists) {
    const auto sample = convert_sample();
    const auto run = ensight::EnsightRun::open(sample.case_file);
    const auto store = Store::open(sample.store);
    const auto& info = store.manifest().chunks.at(2);
    const auto path = sample.store / info.file;
    fs::resize_file(path, info.seal.bytes - 100);
    for (const std::size_t step : {4u, 5u}) {
        const auto message = thrown<FormatError>([&] { (void)store.read_step(step); });
        EXPECT_THAT(message, HasSubstr("chunks/c000002.gch"));
        EXPECT_THAT(message, HasSubstr(fmt::format("the chunk has {} bytes, the manifest lists {}",
                                                   info.seal.bytes - 100, info.seal.bytes)));
        EXPECT_THAT(message, HasSubstr(fmt::format("reading step {} ", step)));
    }
    for (const std::size_t step : {0u, 1u, 2u, 3u, 6u, 7u}) {
        expect_bit_exact(store, run, step);
    }
    const auto report = verify_store(store);
    ASSERT_EQ(report.problems.size(), 1u);
    EXPECT_EQ(report.problems[0].file, "chunks/c000002.gch");
    EXPECT_FALSE(report.problems[0].step);
    EXPECT_THAT(report.problems[0].reason,
                HasSubstr(fmt::format("the chunk has {} bytes, the manifest lists {}",
                                      info.seal.bytes - 100, info.seal.bytes)));
    EXPECT_THAT(report.problems[0].reason, HasSubstr("steps 4 to 5 cannot be read"));
    EXPECT_EQ(report.steps_intact, static_cast<std::size_t>(kSteps - 2));
}

TEST(StoreCorruption, ADeletedChunkIsNamed) {
    const auto sample = convert_sample();
    const auto run = ensight::EnsightRun::open(sample.case_file);
    const auto store = Store::open(sample.store);
    fs::remove(sample.store / "chunks/c000003.gch");
    const auto message = thrown<IoError>([&] { (void)store.read_step(6); });
    EXPECT_THAT(message, HasSubstr("chunks/c000003.gch"));
    EXPECT_THAT(message, HasSubstr("reading step 6 "));
    for (std::size_t step = 0; step < 6; ++step) {
        expect_bit_exact(store, run, step);
    }
    const auto report = verify_store(store);
    ASSERT_EQ(report.problems.size(), 1u);
    EXPECT_EQ(report.problems[0].file, "chunks/c000003.gch");
    EXPECT_THAT(report.problems[0].reason, HasSubstr("No such file"));
    EXPECT_THAT(report.problems[0].reason, HasSubstr("steps 6 to 7 cannot be read"));
    EXPECT_EQ(report.steps_intact, 6u);
}

TEST(StoreCorruption, ACorruptManifestIsNamedWithItsJsonPath) {
    const auto sample = convert_sample();
    const auto manifest = sample.store / kManifestName;
    const auto text = text_of(manifest);
    auto write = [&](const std::string& t) { std::ofstream(manifest, std::ios::binary) << t; };

    // A chunk's directory checksum that is not hex (keys are written in alphabetical order).
    auto broken = text;
    const auto at = broken.rfind("\"directory_hash\": \"", broken.find("chunks/c000001.gch"));
    ASSERT_NE(at, std::string::npos);
    broken.replace(at + 19, 4, "zzzz");
    write(broken);
    auto message = thrown<FormatError>([&] { (void)Store::open(sample.store); });
    EXPECT_THAT(message, HasSubstr(manifest.string()));
    EXPECT_THAT(message, HasSubstr("/chunks/1/directory_hash"));

    // A step's particle count of the wrong type.
    broken = text;
    const auto steps = broken.find("\"steps\": [");
    const auto particles = broken.find("\"particles\": ", steps);
    ASSERT_NE(particles, std::string::npos);
    broken.insert(particles + 13, "\"many\", \"was\": ");
    write(broken);
    message = thrown<FormatError>([&] { (void)Store::open(sample.store); });
    EXPECT_THAT(message, HasSubstr("/steps/0/particles"));

    // Cut short: not JSON any more; the byte where it ends is named.
    write(text.substr(0, text.size() / 2));
    message = thrown<FormatError>([&] { (void)Store::open(sample.store); });
    EXPECT_THAT(message, HasSubstr(manifest.string()));
    EXPECT_THAT(message, HasSubstr("not valid JSON"));

    // A chunk's row count damaged into a huge one: still a valid manifest, so the store opens;
    // the chunk's ID index disagrees, and nothing is sized by the damaged count.
    auto j = nlohmann::json::parse(text);
    j["chunks"][1]["rows"] = std::uint64_t{1} << 50;
    write(j.dump(2));
    {
        const auto store = Store::open(sample.store);
        EXPECT_THAT(thrown<FormatError>([&] { (void)store.read_step(2); }),
                    HasSubstr("chunks/c000001.gch"));
        const auto report = verify_store(store);
        ASSERT_EQ(report.problems.size(), 1u);
        EXPECT_EQ(report.problems[0].file, "chunks/c000001.gch");
        EXPECT_THAT(report.problems[0].reason,
                    HasSubstr(fmt::format("the manifest lists {} rows", std::uint64_t{1} << 50)));
        EXPECT_EQ(report.steps_intact, static_cast<std::size_t>(kSteps - 2));
    }

    // Put back, it opens and verifies.
    write(text);
    EXPECT_TRUE(verify_store(Store::open(sample.store)).intact());
}

// What the manifest fuzzer found: a number out of a double's range escaped as a JSON library
// exception, and chunk step counts whose sum wraps round 2^64 passed as a valid chunk table.
TEST(StoreCorruption, ManifestsTheFuzzerFoundAreRefusedAsFormatErrors) {
    const auto sample = convert_sample();
    const auto manifest = sample.store / kManifestName;
    const auto text = text_of(manifest);
    auto write = [&](const std::string& t) { std::ofstream(manifest, std::ios::binary) << t; };

    auto j = nlohmann::json::parse(text);
    j["steps"][1]["time"] = 0.0;
    auto huge = j.dump();
    huge.replace(huge.find("\"time\":0.0"), 11, "\"time\":1e400");
    write(huge);
    auto message = thrown<FormatError>([&] { (void)Store::open(sample.store); });
    EXPECT_THAT(message, HasSubstr(manifest.string()));
    EXPECT_THAT(message, HasSubstr("number overflow"));

    // Chunk 0 claims 2^64 - 1 steps, chunk 1 two more: 1 step in all, modulo 2^64.
    j = nlohmann::json::parse(text);
    j["chunks"][0]["steps"] = ~std::uint64_t{0};
    j["chunks"][1]["first_step"] = ~std::uint64_t{0};
    j["chunks"] = nlohmann::json::array({j["chunks"][0], j["chunks"][1]});
    j["steps"] = nlohmann::json::array({j["steps"][0]});
    write(j.dump());
    message = thrown<FormatError>([&] { (void)Store::open(sample.store); });
    EXPECT_THAT(message, HasSubstr("/chunks/1"));

    write(text);
    EXPECT_TRUE(verify_store(Store::open(sample.store)).intact());
}

// A chunk whose directory names step 2^32 - 1 (store_chunk_fuzzer found one): the reader's column
// table once took that step's extent as 0 and wrote far past its end. Both blocks are found.
TEST(StoreCorruption, AColumnAtTheLastStepNumberIsFoundWithoutOverflow) {
    const auto path = testing::scratch_path("last-step") / "chunk.gch";
    fs::create_directories(path.parent_path());
    const std::vector<float> a{1.0f, 2.0f};
    const std::vector<float> b{3.0f, 4.0f};
    const BlockKey first{BlockKind::column, 0, 0, "radius"};
    const BlockKey last{BlockKind::column, ~std::uint32_t{0}, ~std::uint32_t{0}, "radius"};
    ChunkWriter writer(path);
    writer.add_values(first, ValueType::float32, 1, std::span<const float>(a), Codec::raw);
    writer.add_values(last, ValueType::float32, 1, std::span<const float>(b), Codec::raw);
    const ChunkReader reader(path, writer.finish());
    for (const auto& [key, values] : {std::pair{first, a}, std::pair{last, b}}) {
        const auto* entry = reader.find(key);
        ASSERT_NE(entry, nullptr) << key.step;
        std::vector<float> out(values.size());
        reader.read(*entry, std::as_writable_bytes(std::span(out)));
        EXPECT_EQ(out, values) << key.step;
    }
    EXPECT_EQ(reader.find(BlockKey{BlockKind::column, 1, 0, "radius"}), nullptr);
}

// A name that is not UTF-8 (an EnSight variable named in Latin-1) cannot go into the manifest:
// a ValueError that says so, not the JSON library's exception.
TEST(StoreCorruption, ANameThatIsNotUtf8IsAValueErrorWhenTheManifestIsWritten) {
    Manifest m;
    m.attributes = {{"position", ValueType::float32, 3, Codec::shuffle_zstd, {}, {}},
                    {"temp\xe9rature", ValueType::float32, 1, Codec::shuffle_zstd, {}, {}}};
    EXPECT_THAT(thrown<ValueError>([&] { (void)manifest_to_json(m); }), HasSubstr("UTF-8"));
}

TEST(StoreCorruption, AFlippedDirectoryByteFailsTheOpeningOfThatChunkAlone) {
    const auto sample = convert_sample("conveyor");  // counts change: presence blocks too
    const auto run = ensight::EnsightRun::open(sample.case_file);
    const auto store = Store::open(sample.store);
    const auto& info = store.manifest().chunks.at(0);
    const auto path = sample.store / info.file;
    std::vector<std::byte> header(kChunkHeaderSize);
    {
        std::ifstream in(path, std::ios::binary);
        in.read(reinterpret_cast<char*>(header.data()),
                static_cast<std::streamsize>(kChunkHeaderSize));
    }
    const auto h = parse_header(header);
    flip_byte(path, h.directory_offset + h.directory_size / 2);
    for (const std::size_t step : {0u, 1u}) {
        const auto message = thrown<FormatError>([&] { (void)store.read_step(step); });
        EXPECT_THAT(message, HasSubstr("chunks/c000000.gch"));
        EXPECT_THAT(message, HasSubstr("the directory fails its checksum"));
    }
    for (std::size_t step = 2; step < static_cast<std::size_t>(kSteps); ++step) {
        expect_bit_exact(store, run, step);
    }
    const auto report = verify_store(store);
    ASSERT_EQ(report.problems.size(), 1u);
    EXPECT_EQ(report.problems[0].file, "chunks/c000000.gch");
    EXPECT_THAT(report.problems[0].reason, HasSubstr("the directory fails its checksum"));
    EXPECT_EQ(report.steps_intact, static_cast<std::size_t>(kSteps - 2));

    // A flipped header byte is caught by the header's own checksum.
    flip_byte(path, h.directory_offset + h.directory_size / 2);  // the directory restored
    flip_byte(path, 20);
    const auto fresh = Store::open(sample.store);
    EXPECT_THAT(thrown<FormatError>([&] { (void)fresh.read_step(0); }),
                HasSubstr("the header fails its checksum"));
    flip_byte(path, 20);
    EXPECT_TRUE(verify_store(Store::open(sample.store)).intact());
}

}  // namespace
}  // namespace granary::store
