#include "formats/mesh/obj_writer.h"

#include <fmt/format.h>

#include "core/error.h"
#include "core/staged_file.h"

namespace granary::mesh {
namespace {

void check_mesh(const std::filesystem::path& path, std::span<const std::array<float, 3>> vertices,
                std::span<const std::array<float, 3>> normals,
                std::span<const std::array<std::uint32_t, 3>> triangles) {
    if (!normals.empty() && normals.size() != vertices.size()) {
        throw ValueError(fmt::format("{}: {} normals for {} vertices", path.string(),
                                     normals.size(), vertices.size()));
    }
    for (std::size_t n = 0; n < triangles.size(); ++n) {
        for (const auto v : triangles[n]) {
            if (v >= vertices.size()) {
                throw ValueError(fmt::format("{}: triangle {} names vertex {} of {}", path.string(),
                                             n, v, vertices.size()));
            }
        }
    }
}

// Text is formatted into a buffer and handed to the file in large pieces.
class ObjText {
  public:
    explicit ObjText(StagedFile& file) : file_(file) {}
    template <typename... Args>
    void line(fmt::format_string<Args...> f, Args&&... args) {
        fmt::format_to(std::back_inserter(buffer_), f, std::forward<Args>(args)...);
        buffer_.push_back('\n');
        if (buffer_.size() > kFlushBytes) {
            flush();
        }
    }
    void flush() {
        file_.write(buffer_.data(), buffer_.size());
        buffer_.clear();
    }

  private:
    static constexpr std::size_t kFlushBytes = 1 << 20;
    StagedFile& file_;
    fmt::memory_buffer buffer_;
};

}  // namespace

void write_obj(const std::filesystem::path& path, std::span<const std::array<float, 3>> vertices,
               std::span<const std::array<float, 3>> normals,
               std::span<const std::array<std::uint32_t, 3>> triangles) {
    check_mesh(path, vertices, normals, triangles);
    StagedFile file(path, "obj", 0);
    ObjText text(file);
    text.line("# granary: {} vertices, {} triangles", vertices.size(), triangles.size());
    for (const auto& v : vertices) {
        text.line("v {} {} {}", v[0], v[1], v[2]);
    }
    for (const auto& n : normals) {
        text.line("vn {} {} {}", n[0], n[1], n[2]);
    }
    for (const auto& t : triangles) {
        if (normals.empty()) {
            text.line("f {} {} {}", std::uint64_t{t[0]} + 1, std::uint64_t{t[1]} + 1,
                      std::uint64_t{t[2]} + 1);
        } else {
            text.line("f {0}//{0} {1}//{1} {2}//{2}", std::uint64_t{t[0]} + 1,
                      std::uint64_t{t[1]} + 1, std::uint64_t{t[2]} + 1);
        }
    }
    text.flush();
    file.commit();
}

}  // namespace granary::mesh
