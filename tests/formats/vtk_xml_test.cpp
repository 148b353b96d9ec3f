// The VTK XML writers without VTK: the file's structure decoded by a small reader of our own
// (header attributes, offsets into the raw appended block, byte counts, values), the errors
// callers get, and the temporaries that must never outlive a writer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "formats/vtk_xml/polydata_files.h"
#include "formats/vtk_xml/polydata_writer.h"
#include "formats/vtk_xml/pvd_writer.h"
#include "tests/support/scratch.h"

namespace fs = std::filesystem;

namespace granary::vtk_xml {
namespace {

fs::path fresh_folder(const std::string& name) {
    fs::path dir = testing::scratch_path(name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

using granary::testing::folder_entries;

std::string read_all(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// One DataArray as the header declares it, with its bytes cut out of the appended block.
struct DecodedArray {
    std::string type;
    int components = 1;
    std::string bytes;

    template <typename T>
    std::vector<T> values() const {
        std::vector<T> out(bytes.size() / sizeof(T));
        std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
        return out;
    }
};

// Reads what we write the way a VTK reader would: the attributes of each appended DataArray
// (keyed "Section/Name"), then at "_" + offset a UInt64 byte count followed by the bytes.
struct DecodedFile {
    std::string header;
    std::map<std::string, DecodedArray> arrays;

    std::string attribute(const std::string& element, const std::string& name) const {
        const std::regex re("<" + element + "[^>]* " + name + "=\"([^\"]*)\"");
        std::smatch m;
        return std::regex_search(header, m, re) ? m[1].str() : std::string("(absent)");
    }
};

DecodedFile decode(const fs::path& path) {
    const std::string text = read_all(path);
    const std::string marker = "<AppendedData encoding=\"raw\">";
    const std::size_t appended = text.find(marker);
    EXPECT_NE(appended, std::string::npos);
    const std::size_t base = text.find('_', appended) + 1;
    DecodedFile file;
    file.header = text.substr(0, appended);

    const std::regex section_re(
        "<(PointData|CellData|Points|Verts|Lines|Polys)>([\\s\\S]*?)</\\1>");
    const std::regex array_re(
        "<DataArray type=\"(\\w+)\" Name=\"([^\"]*)\" NumberOfComponents=\"(\\d+)\" "
        "format=\"appended\" offset=\"(\\d+)\"/>");
    std::uint64_t end = 0;
    for (auto s = std::sregex_iterator(file.header.begin(), file.header.end(), section_re);
         s != std::sregex_iterator(); ++s) {
        const std::string body = (*s)[2].str();
        for (auto a = std::sregex_iterator(body.begin(), body.end(), array_re);
             a != std::sregex_iterator(); ++a) {
            const std::uint64_t offset = std::stoull((*a)[4].str());
            EXPECT_EQ(offset, end) << "arrays should follow each other without gaps";
            std::uint64_t size = 0;
            std::memcpy(&size, text.data() + base + offset, sizeof size);
            DecodedArray array{(*a)[1].str(), std::stoi((*a)[3].str()),
                               text.substr(base + offset + sizeof size, size)};
            EXPECT_EQ(array.bytes.size(), size) << "array runs past the end of the file";
            end = offset + sizeof size + size;
            file.arrays[(*s)[1].str() + "/" + (*a)[2].str()] = std::move(array);
        }
    }
    EXPECT_EQ(text.substr(base + end), "\n  </AppendedData>\n</VTKFile>\n");
    return file;
}

template <typename Body>
std::string error_message(Body&& body) {
    try {
        body();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(PolyDataStreamWriter, WritesDeclaredArraysAtTheirOffsets) {
    const fs::path dir = fresh_folder("out");
    const fs::path path = dir / "particles.vtp";
    PolyDataStreamWriter writer(path, Cells::vertices, ValueType::float32,
                                {{"velocity", ValueType::float32, 3}, {"id", ValueType::uint64}},
                                4);
    writer.set_time(0.125);
    const std::vector<float> xyz{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
    const std::vector<float> velocity{-1, -2, -3, -4, -5, -6, -7, -8, -9, -10, -11, -12};
    const std::vector<std::uint64_t> ids{10, 20, 30, 1ull << 63};
    // Pieces that split tuples and interleave arrays.
    writer.append_points(std::span(xyz).first(5));
    writer.append_point_data(1, std::span(ids).first(1));
    writer.append_point_data(0, std::span(velocity).first(7));
    writer.append_points(std::span(xyz).subspan(5));
    writer.append_point_data(1, std::span(ids).subspan(1));
    writer.append_point_data(0, std::span(velocity).subspan(7));
    EXPECT_FALSE(fs::exists(path)) << "nothing under the final name before finish()";
    writer.finish();

    const DecodedFile file = decode(path);
    EXPECT_NE(file.header.find("<VTKFile type=\"PolyData\" version=\"1.0\" "
                               "byte_order=\"LittleEndian\" header_type=\"UInt64\">"),
              std::string::npos);
    EXPECT_EQ(file.attribute("Piece", "NumberOfPoints"), "4");
    EXPECT_EQ(file.attribute("Piece", "NumberOfVerts"), "4");
    EXPECT_EQ(file.attribute("Piece", "NumberOfLines"), "0");
    EXPECT_NE(file.header.find("Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">0.125<"),
              std::string::npos);
    ASSERT_EQ(file.arrays.size(), 5u);
    EXPECT_EQ(file.arrays.at("Points/Points").type, "Float32");
    EXPECT_EQ(file.arrays.at("Points/Points").components, 3);
    EXPECT_EQ(file.arrays.at("Points/Points").values<float>(), xyz);
    EXPECT_EQ(file.arrays.at("PointData/velocity").values<float>(), velocity);
    EXPECT_EQ(file.arrays.at("PointData/id").type, "UInt64");
    EXPECT_EQ(file.arrays.at("PointData/id").values<std::uint64_t>(), ids);
    EXPECT_EQ(file.arrays.at("Verts/connectivity").type, "Int64");
    EXPECT_EQ(file.arrays.at("Verts/connectivity").values<std::int64_t>(),
              (std::vector<std::int64_t>{0, 1, 2, 3}));
    EXPECT_EQ(file.arrays.at("Verts/offsets").values<std::int64_t>(),
              (std::vector<std::int64_t>{1, 2, 3, 4}));
    EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"particles.vtp"})
        << "the temporaries are gone after finish()";
}

TEST(PolyDataStreamWriter, LinesGetRunningOffsets) {
    const fs::path path = fresh_folder("out") / "paths.vtp";
    PolyDataStreamWriter writer(path, Cells::lines, ValueType::float64, {}, 7);
    const std::vector<double> xyz(3 * 7, 0.5);
    writer.append_points(xyz);
    writer.append_line(1);
    writer.append_line(4);
    writer.append_line(2);
    writer.finish();
    const DecodedFile file = decode(path);
    EXPECT_EQ(file.attribute("Piece", "NumberOfLines"), "3");
    EXPECT_EQ(file.attribute("Piece", "NumberOfVerts"), "0");
    EXPECT_EQ(file.arrays.at("Points/Points").type, "Float64");
    EXPECT_EQ(file.arrays.at("Lines/offsets").values<std::int64_t>(),
              (std::vector<std::int64_t>{1, 5, 7}));
    EXPECT_EQ(file.arrays.at("Lines/connectivity").values<std::int64_t>(),
              (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6}));
}

TEST(PolyDataStreamWriter, ArrayLengthMismatchNamesTheArrayAndTheCounts) {
    const fs::path dir = fresh_folder("out");
    const fs::path path = dir / "short.vtp";
    PolyDataStreamWriter writer(path, Cells::vertices, ValueType::float32,
                                {{"id", ValueType::uint64}, {"velocity", ValueType::float32, 3}},
                                8);
    const std::vector<float> xyz(3 * 8, 1.0F);
    const std::vector<std::uint64_t> ids(7, 1);
    const std::vector<float> velocity(3 * 8, 2.0F);
    writer.append_points(xyz);
    writer.append_point_data(0, ids);
    writer.append_point_data(1, velocity);
    const std::string message = error_message([&] { writer.finish(); });
    EXPECT_NE(message.find("'id'"), std::string::npos) << message;
    EXPECT_NE(message.find("has 7 values, expected 8"), std::string::npos) << message;
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(path));

    // The check comes before anything is closed: the caller may supply the rest and finish.
    const std::vector<std::uint64_t> last{9};
    writer.append_point_data(0, last);
    writer.finish();
    EXPECT_EQ(decode(path).arrays.at("PointData/id").values<std::uint64_t>().back(), 9u);
}

TEST(PolyDataStreamWriter, RejectsWrongTypesAtOnce) {
    const fs::path path = fresh_folder("out") / "typed.vtp";
    PolyDataStreamWriter writer(path, Cells::vertices, ValueType::float32,
                                {{"id", ValueType::uint64}, {"kind", ValueType::int32}}, 2);
    const std::vector<std::int64_t> signed_ids{1, 2};
    const std::vector<double> xyz{1, 2, 3};
    const std::vector<std::int32_t> kinds{1};
    std::string message = error_message([&] { writer.append_point_data(0, signed_ids); });
    EXPECT_NE(message.find("'id'"), std::string::npos) << message;
    EXPECT_NE(message.find("is UInt64, given Int64"), std::string::npos) << message;
    message = error_message([&] { writer.append_points(xyz); });
    EXPECT_NE(message.find("are Float32, given Float64"), std::string::npos) << message;
    message = error_message([&] { writer.append_point_data(2, kinds); });
    EXPECT_NE(message.find("does not exist"), std::string::npos) << message;
    EXPECT_THROW(writer.append_line(3), ValueError);
}

TEST(PolyDataStreamWriter, ChecksLinesAndCoordinates) {
    const fs::path dir = fresh_folder("out");
    {
        PolyDataStreamWriter writer(dir / "lines.vtp", Cells::lines, ValueType::float32, {}, 5);
        const std::vector<float> xyz(3 * 5, 0.0F);
        writer.append_points(xyz);
        EXPECT_THROW(writer.append_line(0), ValueError);
        writer.append_line(4);
        const std::string message = error_message([&] { writer.finish(); });
        EXPECT_NE(message.find("cover 4 points, but it has 5"), std::string::npos) << message;
        const std::string past = error_message([&] { writer.append_line(2); });
        EXPECT_NE(past.find("ends at point 6, past the 5 declared"), std::string::npos) << past;
    }
    {
        PolyDataStreamWriter writer(dir / "partial.vtp", Cells::vertices, ValueType::float32, {},
                                    2);
        const std::vector<float> xyz(4, 0.0F);
        writer.append_points(xyz);
        const std::string message = error_message([&] { writer.finish(); });
        EXPECT_NE(message.find("given 4 coordinates, expected 6 (2 points x 3)"), std::string::npos)
            << message;
    }
    EXPECT_TRUE(fs::is_empty(dir)) << "failed writers leave nothing behind";
}

TEST(PolyDataStreamWriter, RejectsBadSpecs) {
    const fs::path dir = fresh_folder("out");
    EXPECT_THROW(PolyDataStreamWriter(dir / "a.vtp", Cells::vertices, ValueType::int32, {}, 0),
                 ValueError);
    EXPECT_THROW(PolyDataStreamWriter(dir / "a.vtp", Cells::vertices, ValueType::float32,
                                      {{"x", ValueType::int32}, {"x", ValueType::float32}}, 0),
                 ValueError);
    EXPECT_THROW(PolyDataStreamWriter(dir / "a.vtp", Cells::vertices, ValueType::float32,
                                      {{"x", ValueType::int32, 0}}, 0),
                 ValueError);
    EXPECT_THROW(PolyDataStreamWriter(dir / "a.vtp", Cells::vertices, ValueType::float32,
                                      {{"", ValueType::int32}}, 0),
                 ValueError);
    EXPECT_TRUE(fs::is_empty(dir));
}

TEST(PolyDataStreamWriter, UnwritableFolderNamesThePathAndTheReason) {
    const fs::path dir = fresh_folder("out");
    const fs::path missing = dir / "no-such-folder" / "p.vtp";
    std::string message = error_message(
        [&] { PolyDataStreamWriter(missing, Cells::vertices, ValueType::float32, {}, 0); });
    EXPECT_NE(message.find((dir / "no-such-folder").string()), std::string::npos) << message;
    EXPECT_NE(message.find("No such file or directory"), std::string::npos) << message;

    // A regular file where the folder should be fails even for root.
    std::ofstream(dir / "plain") << "x";
    const fs::path under_file = dir / "plain" / "p.vtp";
    EXPECT_THROW(PolyDataStreamWriter(under_file, Cells::vertices, ValueType::float32, {}, 0),
                 IoError);
    message = error_message([&] {
        const std::vector<float> xyz{1, 2, 3};
        write_points_vtp(under_file, xyz);
    });
    EXPECT_NE(message.find(under_file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("Not a directory"), std::string::npos) << message;
}

TEST(PolyDataStreamWriter, DestroyedWithoutFinishLeavesNothing) {
    const fs::path dir = fresh_folder("out");
    {
        PolyDataStreamWriter writer(dir / "abandoned.vtp", Cells::lines, ValueType::float32,
                                    {{"a", ValueType::uint8}, {"b", ValueType::float64, 2}}, 10);
        const std::vector<float> xyz(30, 1.0F);
        writer.append_points(xyz);
        writer.append_line(10);
        EXPECT_EQ(folder_entries(dir).size(), 1u) << "one temporary: the file being written";
        for (const auto& name : folder_entries(dir)) {
            EXPECT_EQ(name.rfind(".abandoned.vtp.", 0), 0u) << name << " is hidden beside it";
        }
    }
    EXPECT_TRUE(fs::is_empty(dir));
}

TEST(PolyDataStreamWriter, RefusesUseAfterFinish) {
    const fs::path path = fresh_folder("out") / "done.vtp";
    PolyDataStreamWriter writer(path, Cells::vertices, ValueType::float32, {}, 0);
    writer.finish();
    const std::vector<float> xyz{1, 2, 3};
    EXPECT_THROW(writer.append_points(xyz), ValueError);
    EXPECT_THROW(writer.finish(), ValueError);
    EXPECT_EQ(decode(path).attribute("Piece", "NumberOfPoints"), "0");
}

TEST(PolyDataStreamWriter, ReplacesAnOldFileWhole) {
    const fs::path path = fresh_folder("out") / "again.vtp";
    std::ofstream(path) << "old contents";
    const std::vector<float> xyz{1, 2, 3};
    write_points_vtp(path, xyz);
    EXPECT_EQ(decode(path).arrays.at("Points/Points").values<float>(), xyz);
}

TEST(PolyDataStreamWriter, FieldDataMustBeFinite) {
    const fs::path dir = fresh_folder("out");
    PolyDataStreamWriter writer(dir / "t.vtp", Cells::vertices, ValueType::float32, {}, 0);
    EXPECT_THROW(writer.set_time(std::nan("")), ValueError);
    EXPECT_THROW(writer.add_field_data("step", {1.0, INFINITY}), ValueError);
    writer.set_time(2.5);
    EXPECT_THROW(writer.set_time(3.0), ValueError) << "TimeValue is given twice";
    writer.finish();
}

// The header's size is fixed by the first append (the arrays are placed after it), so field
// data, which sit in the header, must come first.
TEST(PolyDataStreamWriter, FieldDataAfterTheFirstAppendIsRefused) {
    const fs::path path = fresh_folder("out") / "late.vtp";
    PolyDataStreamWriter writer(path, Cells::vertices, ValueType::float32, {}, 1);
    writer.add_field_data("step", {4.0});
    const std::vector<float> xyz{1, 2, 3};
    writer.append_points(xyz);
    const std::string message = error_message([&] { writer.set_time(1.0); });
    EXPECT_NE(message.find("'TimeValue'"), std::string::npos) << message;
    EXPECT_NE(message.find("add field data first"), std::string::npos) << message;
    writer.finish();
    EXPECT_NE(decode(path).header.find("Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">4<"),
              std::string::npos);
}

// More values than the declared points hold have no place in the file: refused at once, with
// nothing written, so the writer can still finish.
TEST(PolyDataStreamWriter, RefusesMoreThanTheDeclaredPoints) {
    const fs::path dir = fresh_folder("out");
    const fs::path path = dir / "full.vtp";
    PolyDataStreamWriter writer(path, Cells::lines, ValueType::float32, {{"id", ValueType::uint64}},
                                2);
    const std::vector<float> xyz{1, 2, 3, 4, 5, 6, 7};
    std::string message = error_message([&] { writer.append_points(xyz); });
    EXPECT_NE(message.find("declared with 2 points, given 7 coordinates"), std::string::npos)
        << message;
    const std::vector<std::uint64_t> ids{1, 2, 3};
    message = error_message([&] { writer.append_point_data(0, ids); });
    EXPECT_NE(message.find("given 3 values, more than its 2"), std::string::npos) << message;
    writer.append_points(std::span(xyz).first(6));
    writer.append_point_data(0, std::span(ids).first(2));
    writer.append_line(2);
    writer.finish();
    const DecodedFile file = decode(path);
    EXPECT_EQ(file.arrays.at("PointData/id").values<std::uint64_t>(),
              (std::vector<std::uint64_t>{1, 2}));
    EXPECT_EQ(file.arrays.at("Lines/offsets").values<std::int64_t>(), std::vector<std::int64_t>{2});
    EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"full.vtp"});
}

TEST(WritePointsVtp, ChecksLengths) {
    const fs::path path = fresh_folder("out") / "p.vtp";
    const std::vector<double> xyz{1, 2, 3, 4, 5, 6};
    const std::vector<std::int32_t> kind{1, 2, 3};
    const std::string message =
        error_message([&] { write_points_vtp(path, xyz, {NamedArray::of("kind", kind)}); });
    EXPECT_NE(message.find("'kind'"), std::string::npos) << message;
    EXPECT_NE(message.find("has 3 values, expected 2"), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(path));
}

TEST(WriteTrianglesVtp, WritesPolysAndChecksIndices) {
    const fs::path dir = fresh_folder("out");
    const std::vector<float> xyz{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const std::vector<std::uint32_t> triangles{0, 1, 2, 1, 3, 2};
    const std::vector<std::int32_t> wall{7, 8};
    write_triangles_vtp(dir / "mesh.vtp", xyz, triangles, {}, {NamedArray::of("wall", wall)});
    const DecodedFile file = decode(dir / "mesh.vtp");
    EXPECT_EQ(file.attribute("Piece", "NumberOfPolys"), "2");
    EXPECT_EQ(file.arrays.at("Polys/connectivity").values<std::int64_t>(),
              (std::vector<std::int64_t>{0, 1, 2, 1, 3, 2}));
    EXPECT_EQ(file.arrays.at("Polys/offsets").values<std::int64_t>(),
              (std::vector<std::int64_t>{3, 6}));
    EXPECT_EQ(file.arrays.at("CellData/wall").values<std::int32_t>(), wall);

    const std::vector<std::int64_t> bad{0, 1, 4};
    std::string message = error_message([&] { write_triangles_vtp(dir / "bad.vtp", xyz, bad); });
    EXPECT_NE(message.find("triangle 0"), std::string::npos) << message;
    EXPECT_NE(message.find("uses point 4, but there are 4"), std::string::npos) << message;
    const std::vector<std::int64_t> negative{0, -1, 2};
    EXPECT_THROW(write_triangles_vtp(dir / "bad.vtp", xyz, negative), ValueError);
    const std::vector<std::int64_t> ragged{0, 1};
    EXPECT_THROW(write_triangles_vtp(dir / "bad.vtp", xyz, ragged), ValueError);
    message = error_message([&] {
        write_triangles_vtp(dir / "bad.vtp", xyz, triangles, {},
                            {NamedArray::of("wall", std::span(wall).first(1))});
    });
    EXPECT_NE(message.find("cell-data array 'wall'"), std::string::npos) << message;
    EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"mesh.vtp"});
}

TEST(WritePvd, ListsEntriesWithRelativeFiles) {
    const fs::path dir = fresh_folder("out");
    const fs::path path = dir / "run.pvd";
    write_pvd(
        path,
        {{0.0, 0, "run_0.vtp"}, {0.5, 0, dir / "steps" / "run_1.vtp"}, {1e-3, 1, "a&b \"q\".vtp"}});
    EXPECT_EQ(read_all(path),
              "<?xml version=\"1.0\"?>\n"
              "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
              "  <Collection>\n"
              "    <DataSet timestep=\"0\" part=\"0\" file=\"run_0.vtp\"/>\n"
              "    <DataSet timestep=\"0.5\" part=\"0\" file=\"steps/run_1.vtp\"/>\n"
              "    <DataSet timestep=\"0.001\" part=\"1\" file=\"a&amp;b &quot;q&quot;.vtp\"/>\n"
              "  </Collection>\n"
              "</VTKFile>\n");
    EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"run.pvd"});
    EXPECT_THROW(write_pvd(path, {{std::nan(""), 0, "x.vtp"}}), ValueError);
    EXPECT_THROW(write_pvd(path, {{0.0, 0, ""}}), ValueError);
    EXPECT_THROW(write_pvd(dir / "missing" / "run.pvd", {}), IoError);
    EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"run.pvd"});
}

}  // namespace
}  // namespace granary::vtk_xml
