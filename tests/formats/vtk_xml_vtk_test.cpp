// Our VTK XML files read back by VTK's own readers (vtkXMLPolyDataReader, and vtkXMLDataParser
// for the .pvd collection, as ParaView reads them): every coordinate, value and cell compared
// bit for bit with what was appended, for every value type, in pieces that split tuples.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <vtkAOSDataArrayTemplate.h>
#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "formats/vtk_xml/polydata_files.h"
#include "formats/vtk_xml/polydata_writer.h"
#include "formats/vtk_xml/pvd_writer.h"
#include "tests/support/scratch.h"
#include "tests/support/vtp_read.h"

namespace fs = std::filesystem;

namespace granary::vtk_xml {
namespace {

using testing::read_vtp_with_vtk;

// VTK stores 64-bit integers as (unsigned) long long, <cstdint> as (unsigned) long here.
template <typename T>
using VtkElement =
    std::conditional_t<std::is_integral_v<T> && sizeof(T) == 8,
                       std::conditional_t<std::is_signed_v<T>, vtkTypeInt64, vtkTypeUInt64>, T>;

// Floats compared by their bits, so NaN, -0 and denormals must survive exactly too.
template <typename T>
auto bits(T value) {
    if constexpr (std::is_floating_point_v<T>) {
        return std::bit_cast<std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>(
            value);
    } else {
        return value;
    }
}

template <typename T>
void expect_array(vtkAbstractArray* array, int vtk_type, int components,
                  const std::vector<T>& expected, const std::string& what) {
    ASSERT_NE(array, nullptr) << what << " is missing";
    EXPECT_EQ(array->GetDataType(), vtk_type) << what;
    EXPECT_EQ(array->GetNumberOfComponents(), components) << what;
    ASSERT_EQ(static_cast<std::size_t>(array->GetNumberOfValues()), expected.size()) << what;
    auto* typed = vtkArrayDownCast<vtkAOSDataArrayTemplate<VtkElement<T>>>(array);
    ASSERT_NE(typed, nullptr) << what << " has another element type";
    const VtkElement<T>* got = typed->GetPointer(0);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
        if (bits(got[i]) != bits(static_cast<VtkElement<T>>(expected[i])) && wrong++ < 5) {
            ADD_FAILURE() << what << "[" << i << "] is " << +got[i] << ", wrote " << +expected[i];
        }
    }
    EXPECT_EQ(wrong, 0u) << what;
}

// The cells of one kind, each as its point ids.
std::vector<std::vector<vtkIdType>> cells_of(vtkCellArray* cells) {
    std::vector<std::vector<vtkIdType>> out;
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < cells->GetNumberOfCells(); ++c) {
        cells->GetCellAtId(c, ids);
        out.emplace_back(ids->begin(), ids->end());
    }
    return out;
}

// Appends several streams to a writer in turns, each in pieces of a different, changing size
// that split tuples, so interleaving and piece boundaries are exercised together.
class Interleaver {
  public:
    template <typename T>
    void add(const std::vector<T>& values, std::size_t base_piece,
             std::function<void(std::span<const T>)> append) {
        streams_.push_back(
            [&values, base_piece, append, done = std::size_t{0}, turn = std::size_t{0}]() mutable {
                const std::size_t piece =
                    std::min(values.size() - done, base_piece + (turn++ * 5) % 23);
                append(std::span<const T>(values).subspan(done, piece));
                done += piece;
                return done < values.size();
            });
    }
    void run() {
        bool more = true;
        while (more) {
            more = false;
            for (auto& stream : streams_) {
                more = stream() || more;
            }
        }
    }

  private:
    std::vector<std::function<bool()>> streams_;
};

// Distinct, awkward values for every type: signs, the ends of each range, and for float32 the
// IEEE specials.
struct ParticleData {
    explicit ParticleData(std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) {
            const auto d = static_cast<double>(i);
            for (int k = 0; k < 3; ++k) {
                xyz_f.push_back(static_cast<float>(std::sin(d * 0.37 + k) * 123.456));
                xyz_d.push_back(std::cos(d * 0.11 + k) * 9.87654321e5);
                velocity.push_back(static_cast<float>(d * 1e-3 - k));
            }
            ids.push_back((std::uint64_t{1} << 60) + i * 977);
            kind.push_back(static_cast<std::int32_t>(i % 7) - 3);
            radius.push_back(1e-3 + d * 1e-9);
            for (int k = 0; k < 4; ++k) {
                rgba.push_back(
                    static_cast<std::uint8_t>((i * 4 + static_cast<std::size_t>(k)) % 256));
            }
            tag.push_back(std::numeric_limits<std::int64_t>::min() + static_cast<std::int64_t>(i));
            count.push_back(std::numeric_limits<std::uint32_t>::max() -
                            static_cast<std::uint32_t>(i));
        }
        velocity[0] = -0.0F;
        velocity[1] = std::numeric_limits<float>::denorm_min();
        velocity[2] = std::numeric_limits<float>::max();
        velocity[3] = std::numeric_limits<float>::quiet_NaN();
        velocity[4] = -std::numeric_limits<float>::infinity();
    }
    std::vector<float> xyz_f;
    std::vector<double> xyz_d;
    std::vector<float> velocity;
    std::vector<std::uint64_t> ids;
    std::vector<std::int32_t> kind;
    std::vector<double> radius;
    std::vector<std::uint8_t> rgba;
    std::vector<std::int64_t> tag;
    std::vector<std::uint32_t> count;
};

const std::string kAwkwardName = "size & <\xc2\xb5m> \"d\"";

std::vector<ArraySpec> particle_specs() {
    return {{"velocity", ValueType::float32, 3}, {"id", ValueType::uint64},
            {"kind", ValueType::int32},          {kAwkwardName, ValueType::float64},
            {"rgba", ValueType::uint8, 4},       {"tag", ValueType::int64},
            {"count", ValueType::uint32}};
}

void add_particle_streams(Interleaver& mix, PolyDataStreamWriter& writer, const ParticleData& d) {
    auto& w = writer;
    mix.add<float>(d.velocity, 4, [&w](std::span<const float> v) { w.append_point_data(0, v); });
    mix.add<std::uint64_t>(d.ids, 3,
                           [&w](std::span<const std::uint64_t> v) { w.append_point_data(1, v); });
    mix.add<std::int32_t>(d.kind, 9,
                          [&w](std::span<const std::int32_t> v) { w.append_point_data(2, v); });
    mix.add<double>(d.radius, 1, [&w](std::span<const double> v) { w.append_point_data(3, v); });
    mix.add<std::uint8_t>(d.rgba, 6,
                          [&w](std::span<const std::uint8_t> v) { w.append_point_data(4, v); });
    mix.add<std::int64_t>(d.tag, 2,
                          [&w](std::span<const std::int64_t> v) { w.append_point_data(5, v); });
    mix.add<std::uint32_t>(d.count, 8,
                           [&w](std::span<const std::uint32_t> v) { w.append_point_data(6, v); });
}

void expect_particle_data(vtkPolyData* data, const ParticleData& d) {
    vtkPointData* pd = data->GetPointData();
    EXPECT_EQ(pd->GetNumberOfArrays(), 7);
    expect_array(pd->GetAbstractArray("velocity"), VTK_FLOAT, 3, d.velocity, "velocity");
    expect_array(pd->GetAbstractArray("id"), VTK_TYPE_UINT64, 1, d.ids, "id");
    expect_array(pd->GetAbstractArray("kind"), VTK_INT, 1, d.kind, "kind");
    expect_array(pd->GetAbstractArray(kAwkwardName.c_str()), VTK_DOUBLE, 1, d.radius, "radius");
    expect_array(pd->GetAbstractArray("rgba"), VTK_UNSIGNED_CHAR, 4, d.rgba, "rgba");
    expect_array(pd->GetAbstractArray("tag"), VTK_TYPE_INT64, 1, d.tag, "tag");
    expect_array(pd->GetAbstractArray("count"), VTK_UNSIGNED_INT, 1, d.count, "count");
}

void expect_vertices(vtkPolyData* data, std::size_t n) {
    EXPECT_EQ(data->GetNumberOfVerts(), static_cast<vtkIdType>(n));
    EXPECT_EQ(data->GetNumberOfLines(), 0);
    EXPECT_EQ(data->GetNumberOfPolys(), 0);
    const auto cells = cells_of(data->GetVerts());
    ASSERT_EQ(cells.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(cells[i], std::vector<vtkIdType>{static_cast<vtkIdType>(i)}) << "vertex " << i;
    }
}

TEST(VtkReadsVtkXml, StreamedFloat32ParticlesWithEveryValueType) {
    const std::size_t n = 1009;
    const ParticleData d(n);
    const fs::path path = testing::scratch_path("particles.vtp");
    PolyDataStreamWriter writer(path, Cells::vertices, ValueType::float32, particle_specs(), n);
    writer.set_time(0.1);
    Interleaver mix;
    mix.add<float>(d.xyz_f, 7, [&writer](std::span<const float> v) { writer.append_points(v); });
    add_particle_streams(mix, writer, d);
    mix.run();
    writer.finish();

    const auto data = read_vtp_with_vtk(path);
    ASSERT_EQ(data->GetNumberOfPoints(), static_cast<vtkIdType>(n));
    expect_array(data->GetPoints()->GetData(), VTK_FLOAT, 3, d.xyz_f, "points");
    expect_particle_data(data, d);
    expect_vertices(data, n);
    vtkDataArray* time = data->GetFieldData()->GetArray("TimeValue");
    ASSERT_NE(time, nullptr);
    EXPECT_EQ(time->GetNumberOfTuples(), 1);
    EXPECT_EQ(time->GetComponent(0, 0), 0.1);
}

TEST(VtkReadsVtkXml, StreamedFloat64Particles) {
    const std::size_t n = 517;
    const ParticleData d(n);
    const fs::path path = testing::scratch_path("particles64.vtp");
    PolyDataStreamWriter writer(path, Cells::vertices, ValueType::float64, particle_specs(), n);
    writer.add_field_data("step", {12.0, -3.5});
    Interleaver mix;
    add_particle_streams(mix, writer, d);
    mix.add<double>(d.xyz_d, 5, [&writer](std::span<const double> v) { writer.append_points(v); });
    mix.run();
    writer.finish();

    const auto data = read_vtp_with_vtk(path);
    expect_array(data->GetPoints()->GetData(), VTK_DOUBLE, 3, d.xyz_d, "points");
    expect_particle_data(data, d);
    expect_vertices(data, n);
    vtkDataArray* step = data->GetFieldData()->GetArray("step");
    ASSERT_NE(step, nullptr);
    ASSERT_EQ(step->GetNumberOfValues(), 2);
    EXPECT_EQ(step->GetComponent(0, 0), 12.0);
    EXPECT_EQ(step->GetComponent(1, 0), -3.5);
}

// Polylines of many lengths, one-point lines included (a particle seen in one step). Empty
// lines are refused by the writer (see PolyDataStreamWriter::append_line).
TEST(VtkReadsVtkXml, StreamedPolylines) {
    std::vector<std::uint64_t> sizes{1, 5, 2, 17, 1, 1, 3, 250, 1, 64, 2, 9};
    for (std::uint64_t i = 0; i < 40; ++i) {
        sizes.push_back(1 + (i * 37) % 11);
    }
    std::uint64_t total = 0;
    for (const auto s : sizes) {
        total += s;
    }
    std::vector<float> xyz;
    std::vector<std::uint64_t> ids;
    std::vector<double> time;
    for (std::uint64_t i = 0; i < total; ++i) {
        xyz.insert(xyz.end(), {static_cast<float>(i), static_cast<float>(i) * 0.5F, -1.0F});
        ids.push_back(i * 3 + 1);
        time.push_back(static_cast<double>(i) / 7.0);
    }

    const fs::path path = testing::scratch_path("paths.vtp");
    PolyDataStreamWriter writer(path, Cells::lines, ValueType::float32,
                                {{"id", ValueType::uint64}, {"time", ValueType::float64}}, total);
    // Line sizes arrive interleaved with the points, before, during and after them.
    Interleaver mix;
    mix.add<float>(xyz, 13, [&writer](std::span<const float> v) { writer.append_points(v); });
    mix.add<std::uint64_t>(sizes, 1, [&writer](std::span<const std::uint64_t> v) {
        for (const auto s : v) {
            writer.append_line(s);
        }
    });
    mix.add<std::uint64_t>(
        ids, 2, [&writer](std::span<const std::uint64_t> v) { writer.append_point_data(0, v); });
    mix.add<double>(time, 31,
                    [&writer](std::span<const double> v) { writer.append_point_data(1, v); });
    mix.run();
    writer.finish();

    const auto data = read_vtp_with_vtk(path);
    ASSERT_EQ(data->GetNumberOfPoints(), static_cast<vtkIdType>(total));
    expect_array(data->GetPoints()->GetData(), VTK_FLOAT, 3, xyz, "points");
    expect_array(data->GetPointData()->GetAbstractArray("id"), VTK_TYPE_UINT64, 1, ids, "id");
    expect_array(data->GetPointData()->GetAbstractArray("time"), VTK_DOUBLE, 1, time, "time");
    EXPECT_EQ(data->GetNumberOfVerts(), 0);
    ASSERT_EQ(data->GetNumberOfLines(), static_cast<vtkIdType>(sizes.size()));

    vtkDataArray* offsets = data->GetLines()->GetOffsetsArray();
    vtkDataArray* connectivity = data->GetLines()->GetConnectivityArray();
    ASSERT_EQ(offsets->GetNumberOfValues(), static_cast<vtkIdType>(sizes.size() + 1));
    ASSERT_EQ(connectivity->GetNumberOfValues(), static_cast<vtkIdType>(total));
    std::uint64_t start = 0;
    for (std::size_t c = 0; c < sizes.size(); ++c) {
        EXPECT_EQ(offsets->GetTuple1(static_cast<vtkIdType>(c)), static_cast<double>(start));
        start += sizes[c];
    }
    EXPECT_EQ(offsets->GetTuple1(static_cast<vtkIdType>(sizes.size())), static_cast<double>(total));
    for (std::uint64_t i = 0; i < total; ++i) {
        ASSERT_EQ(connectivity->GetTuple1(static_cast<vtkIdType>(i)), static_cast<double>(i));
    }
    const auto cells = cells_of(data->GetLines());
    start = 0;
    for (std::size_t c = 0; c < sizes.size(); ++c) {
        ASSERT_EQ(cells[c].size(), sizes[c]) << "line " << c;
        for (std::size_t k = 0; k < cells[c].size(); ++k) {
            EXPECT_EQ(cells[c][k], static_cast<vtkIdType>(start + k));
        }
        start += sizes[c];
    }
}

TEST(VtkReadsVtkXml, EmptyFiles) {
    const fs::path points = testing::scratch_path("empty-points.vtp");
    PolyDataStreamWriter(points, Cells::vertices, ValueType::float32, {{"id", ValueType::uint64}},
                         0)
        .finish();
    auto data = read_vtp_with_vtk(points);
    EXPECT_EQ(data->GetNumberOfPoints(), 0);
    EXPECT_EQ(data->GetNumberOfVerts(), 0);

    const fs::path lines = testing::scratch_path("empty-lines.vtp");
    PolyDataStreamWriter(lines, Cells::lines, ValueType::float64, {}, 0).finish();
    data = read_vtp_with_vtk(lines);
    EXPECT_EQ(data->GetNumberOfPoints(), 0);
    EXPECT_EQ(data->GetNumberOfLines(), 0);
}

TEST(VtkReadsVtkXml, InMemoryPoints) {
    const ParticleData d(300);
    const fs::path path = testing::scratch_path("memory.vtp");
    write_points_vtp(path, d.xyz_d,
                     {NamedArray::of("id", d.ids), NamedArray::of("velocity", d.velocity, 3),
                      NamedArray::of("rgba", d.rgba, 4)});
    const auto data = read_vtp_with_vtk(path);
    expect_array(data->GetPoints()->GetData(), VTK_DOUBLE, 3, d.xyz_d, "points");
    expect_array(data->GetPointData()->GetAbstractArray("id"), VTK_TYPE_UINT64, 1, d.ids, "id");
    expect_array(data->GetPointData()->GetAbstractArray("velocity"), VTK_FLOAT, 3, d.velocity,
                 "velocity");
    expect_array(data->GetPointData()->GetAbstractArray("rgba"), VTK_UNSIGNED_CHAR, 4, d.rgba,
                 "rgba");
    expect_vertices(data, 300);
}

// The twelve triangles of a unit cube's faces, with values per corner and per face.
template <typename Index, typename Real>
void check_cube() {
    std::vector<Real> xyz;
    std::vector<double> temperature;
    for (int i = 0; i < 8; ++i) {
        xyz.insert(xyz.end(), {static_cast<Real>(i & 1), static_cast<Real>((i >> 1) & 1),
                               static_cast<Real>((i >> 2) & 1)});
        temperature.push_back(300.0 + i * 0.1);
    }
    const std::vector<Index> triangles{0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                       2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    std::vector<std::int32_t> wall;
    std::vector<std::uint8_t> colour;
    for (int t = 0; t < 12; ++t) {
        wall.push_back(t / 2);
        colour.insert(colour.end(), {static_cast<std::uint8_t>(t * 20), 7, 255});
    }
    const fs::path path = testing::scratch_path("cube.vtp");
    write_triangles_vtp(path, xyz, triangles, {NamedArray::of("temperature", temperature)},
                        {NamedArray::of("wall", wall), NamedArray::of("colour", colour, 3)});

    const auto data = read_vtp_with_vtk(path);
    expect_array(data->GetPoints()->GetData(), std::is_same_v<Real, float> ? VTK_FLOAT : VTK_DOUBLE,
                 3, xyz, "points");
    expect_array(data->GetPointData()->GetAbstractArray("temperature"), VTK_DOUBLE, 1, temperature,
                 "temperature");
    expect_array(data->GetCellData()->GetAbstractArray("wall"), VTK_INT, 1, wall, "wall");
    expect_array(data->GetCellData()->GetAbstractArray("colour"), VTK_UNSIGNED_CHAR, 3, colour,
                 "colour");
    EXPECT_EQ(data->GetNumberOfVerts(), 0);
    ASSERT_EQ(data->GetNumberOfPolys(), 12);
    const auto cells = cells_of(data->GetPolys());
    for (std::size_t t = 0; t < 12; ++t) {
        const std::vector<vtkIdType> expected{static_cast<vtkIdType>(triangles[3 * t]),
                                              static_cast<vtkIdType>(triangles[3 * t + 1]),
                                              static_cast<vtkIdType>(triangles[3 * t + 2])};
        EXPECT_EQ(cells[t], expected) << "triangle " << t;
    }
}

TEST(VtkReadsVtkXml, Triangles) {
    check_cube<std::uint32_t, float>();
    check_cube<std::int64_t, double>();
}

TEST(VtkReadsVtkXml, CollectionOfThreeSteps) {
    const fs::path dir = testing::scratch_path("collection");
    fs::create_directories(dir / "steps");
    const std::vector<double> times{0.0, 0.25, 1.0 / 3.0};
    const std::vector<fs::path> files{"steps/run_0.vtp", dir / "steps" / "run_1.vtp",
                                      "steps/run_2.vtp"};
    std::vector<PvdEntry> entries;
    for (std::size_t s = 0; s < 3; ++s) {
        const fs::path file = files[s].is_absolute() ? files[s] : dir / files[s];
        PolyDataStreamWriter writer(file, Cells::vertices, ValueType::float32,
                                    {{"step", ValueType::int32}}, s + 2);
        writer.set_time(times[s]);
        const std::vector<float> xyz(3 * (s + 2), static_cast<float>(s));
        const std::vector<std::int32_t> step(s + 2, static_cast<std::int32_t>(s));
        writer.append_points(xyz);
        writer.append_point_data(0, step);
        writer.finish();
        entries.push_back({times[s], 0, files[s]});
    }
    const fs::path pvd = dir / "run.pvd";
    write_pvd(pvd, entries);

    vtkNew<vtkXMLDataParser> parser;
    parser->SetFileName(pvd.c_str());
    ASSERT_EQ(parser->Parse(), 1);
    vtkXMLDataElement* root = parser->GetRootElement();
    ASSERT_NE(root, nullptr);
    EXPECT_STREQ(root->GetName(), "VTKFile");
    EXPECT_STREQ(root->GetAttribute("type"), "Collection");
    ASSERT_EQ(root->GetNumberOfNestedElements(), 1);
    vtkXMLDataElement* collection = root->GetNestedElement(0);
    EXPECT_STREQ(collection->GetName(), "Collection");
    ASSERT_EQ(collection->GetNumberOfNestedElements(), 3);
    for (int s = 0; s < 3; ++s) {
        vtkXMLDataElement* entry = collection->GetNestedElement(s);
        EXPECT_STREQ(entry->GetName(), "DataSet");
        const double t = std::strtod(entry->GetAttribute("timestep"), nullptr);
        EXPECT_EQ(t, times[static_cast<std::size_t>(s)]);
        EXPECT_STREQ(entry->GetAttribute("part"), "0");
        const std::string file = entry->GetAttribute("file");
        EXPECT_EQ(file, "steps/run_" + std::to_string(s) + ".vtp");
        const auto data = read_vtp_with_vtk(dir / file);
        ASSERT_EQ(data->GetNumberOfPoints(), s + 2);
        expect_array(data->GetPointData()->GetAbstractArray("step"), VTK_INT, 1,
                     std::vector<std::int32_t>(static_cast<std::size_t>(s) + 2, s), "step");
        EXPECT_EQ(data->GetFieldData()->GetArray("TimeValue")->GetComponent(0, 0), t);
    }
}

long max_rss_kib() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss;
}

// Two million particles in small pieces: the writer's memory must not grow with the points
// (the data is 48 MB; the writer holds only its fixed buffers), and VTK reads every value.
TEST(VtkReadsVtkXml, TwoMillionStreamedPointsInBoundedMemory) {
    constexpr std::size_t n = 2'000'000;
    constexpr std::size_t piece = 4096;
    const auto x = [](std::size_t i) { return static_cast<float>(i) * 0.25F; };
    const auto id = [](std::size_t i) { return std::uint64_t{i} * 2654435761u; };
    const fs::path path = testing::scratch_path("big.vtp");

    const long before = max_rss_kib();
    {
        PolyDataStreamWriter writer(
            path, Cells::vertices, ValueType::float32,
            {{"id", ValueType::uint64}, {"velocity", ValueType::float32, 3}}, n);
        std::vector<float> xyz(3 * piece);
        std::vector<std::uint64_t> ids(piece);
        for (std::size_t start = 0; start < n; start += piece) {
            const std::size_t m = std::min(piece, n - start);
            for (std::size_t k = 0; k < m; ++k) {
                const std::size_t i = start + k;
                xyz[3 * k] = x(i);
                xyz[3 * k + 1] = -x(i);
                xyz[3 * k + 2] = 1.0F;
                ids[k] = id(i);
            }
            writer.append_points(std::span(xyz).first(3 * m));
            writer.append_point_data(0, std::span(ids).first(m));
            writer.append_point_data(1, std::span(xyz).first(3 * m));
        }
        writer.finish();
    }
    const long growth_kib = max_rss_kib() - before;
    EXPECT_LT(growth_kib, 16 * 1024) << "peak memory grew by " << growth_kib << " KiB";
    EXPECT_GT(fs::file_size(path), n * 32);

    const auto data = read_vtp_with_vtk(path);
    ASSERT_EQ(data->GetNumberOfPoints(), static_cast<vtkIdType>(n));
    EXPECT_EQ(data->GetNumberOfVerts(), static_cast<vtkIdType>(n));
    const auto* points =
        vtkArrayDownCast<vtkAOSDataArrayTemplate<float>>(data->GetPoints()->GetData());
    const auto* ids = vtkArrayDownCast<vtkAOSDataArrayTemplate<vtkTypeUInt64>>(
        data->GetPointData()->GetAbstractArray("id"));
    const auto* velocity = vtkArrayDownCast<vtkAOSDataArrayTemplate<float>>(
        data->GetPointData()->GetAbstractArray("velocity"));
    ASSERT_TRUE(points != nullptr && ids != nullptr && velocity != nullptr);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const auto j = static_cast<vtkIdType>(i);
        const bool ok = points->GetValue(3 * j) == x(i) && points->GetValue(3 * j + 1) == -x(i) &&
                        points->GetValue(3 * j + 2) == 1.0F && ids->GetValue(j) == id(i) &&
                        velocity->GetValue(3 * j) == x(i);
        wrong += ok ? 0 : 1;
    }
    EXPECT_EQ(wrong, 0u);
    fs::remove(path);
}

}  // namespace
}  // namespace granary::vtk_xml
