#include "formats/image/exr_image.h"

#include <OpenEXR/Iex.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfVersion.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <exception>
#include <new>
#include <optional>
#include <vector>

#include "core/error.h"
#include "formats/image/image_file.h"

namespace granary::image {
namespace {

constexpr const char* kSceneDiagonal = "granary:sceneDiagonal";
// Larger than any picture we render, small enough that a damaged header cannot make us
// allocate without bound.
constexpr std::int64_t kMaxSide = 1 << 16;
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 28;

// OpenEXR writes through this so that the whole file reaches disk in one atomic step.
class MemoryOStream final : public Imf::OStream {
  public:
    explicit MemoryOStream(const std::string& name) : Imf::OStream(name.c_str()) {}
    void write(const char c[], int n) override {
        const auto count = static_cast<std::size_t>(n);
        if (position_ + count > bytes_.size()) {
            bytes_.resize(position_ + count);
        }
        std::memcpy(bytes_.data() + position_, c, count);
        position_ += count;
    }
    std::uint64_t tellp() override { return position_; }
    void seekp(std::uint64_t pos) override { position_ = static_cast<std::size_t>(pos); }
    [[nodiscard]] const std::string& bytes() const { return bytes_; }

  private:
    std::string bytes_;
    std::size_t position_ = 0;
};

class MemoryIStream final : public Imf::IStream {
  public:
    MemoryIStream(const std::string& name, const std::string& bytes)
        : Imf::IStream(name.c_str()), bytes_(bytes) {}
    bool read(char c[], int n) override {
        const auto count = static_cast<std::size_t>(n);
        if (position_ > bytes_.size() || count > bytes_.size() - position_) {
            throw Iex::InputExc("unexpected end of file");
        }
        std::memcpy(c, bytes_.data() + position_, count);
        position_ += count;
        return position_ < bytes_.size();
    }
    std::uint64_t tellg() override { return position_; }
    void seekg(std::uint64_t pos) override { position_ = static_cast<std::size_t>(pos); }

  private:
    const std::string& bytes_;
    std::size_t position_ = 0;
};

struct ChannelSpec {
    const char* name;
    Imf::PixelType type;
};
constexpr ChannelSpec kChannels[] = {
    {"R", Imf::FLOAT}, {"G", Imf::FLOAT},     {"B", Imf::FLOAT},    {"A", Imf::FLOAT},
    {"Z", Imf::FLOAT}, {"object", Imf::UINT}, {"id.lo", Imf::UINT}, {"id.hi", Imf::UINT},
};

const char* type_name(Imf::PixelType t) {
    switch (t) {
        case Imf::UINT:
            return "UINT";
        case Imf::HALF:
            return "HALF";
        case Imf::FLOAT:
            return "FLOAT";
        default:
            return "unknown";
    }
}

// Checks that every channel is there with a type we can read exactly.
void check_channels(const std::string& path, const Imf::ChannelList& channels) {
    for (const auto& spec : kChannels) {
        const Imf::Channel* c = channels.findChannel(spec.name);
        if (c == nullptr) {
            throw FormatError(path, std::nullopt, std::nullopt,
                              fmt::format("no channel '{}' (a Granary framebuffer has R, G, B, A, "
                                          "Z, object, id.lo and id.hi)",
                                          spec.name));
        }
        const bool ok = spec.type == Imf::UINT ? c->type == Imf::UINT : c->type != Imf::UINT;
        if (!ok) {
            throw FormatError(path, std::nullopt, std::nullopt,
                              fmt::format("channel '{}' is {}, expected {}", spec.name,
                                          type_name(c->type), type_name(spec.type)));
        }
        if (c->xSampling != 1 || c->ySampling != 1) {
            throw FormatError(path, std::nullopt, std::nullopt,
                              fmt::format("channel '{}' is subsampled", spec.name));
        }
    }
}

void insert_slice(Imf::FrameBuffer& out, const char* name, Imf::PixelType type, const void* base,
                  const Imath::Box2i& window, std::size_t x_stride) {
    const std::size_t width =
        static_cast<std::size_t>(window.max.x) - static_cast<std::size_t>(window.min.x) + 1;
    out.insert(name, Imf::Slice::Make(type, base, window, x_stride, x_stride * width));
}

// The file's channels laid over a framebuffer's arrays (interleaved RGBA, then one array per
// channel), for writing and for reading alike.
Imf::FrameBuffer framebuffer_slices(const float* rgba, const float* depth,
                                    const std::uint32_t* object, const std::uint32_t* id_lo,
                                    const std::uint32_t* id_hi, const Imath::Box2i& window) {
    Imf::FrameBuffer slices;
    for (int c = 0; c < 4; ++c) {
        insert_slice(slices, kChannels[c].name, Imf::FLOAT, rgba + c, window, 4 * sizeof(float));
    }
    insert_slice(slices, "Z", Imf::FLOAT, depth, window, sizeof(float));
    insert_slice(slices, "object", Imf::UINT, object, window, sizeof(std::uint32_t));
    insert_slice(slices, "id.lo", Imf::UINT, id_lo, window, sizeof(std::uint32_t));
    insert_slice(slices, "id.hi", Imf::UINT, id_hi, window, sizeof(std::uint32_t));
    return slices;
}

}  // namespace

void write_exr(const std::string& path, const render::Framebuffer& fb) {
    check_framebuffer(fb, path);
    const auto n = fb.pixel_count();
    std::vector<std::uint32_t> id_lo(n);
    std::vector<std::uint32_t> id_hi(n);
    for (std::size_t i = 0; i < n; ++i) {
        id_lo[i] = static_cast<std::uint32_t>(fb.id[i]);
        id_hi[i] = static_cast<std::uint32_t>(fb.id[i] >> 32);
    }

    MemoryOStream stream(path);
    try {
        Imf::Header header(fb.width, fb.height);
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const auto& spec : kChannels) {
            header.channels().insert(spec.name, Imf::Channel(spec.type));
        }
        header.insert(kSceneDiagonal, Imf::FloatAttribute(fb.scene_diagonal));

        const Imath::Box2i window = header.dataWindow();
        const auto slices = framebuffer_slices(fb.rgba.data(), fb.depth.data(), fb.object.data(),
                                               id_lo.data(), id_hi.data(), window);

        // The file's line offset table is written when `file` closes.
        Imf::OutputFile file(stream, header);
        file.setFrameBuffer(slices);
        file.writePixels(fb.height);
    } catch (const std::exception& e) {
        throw IoError(fmt::format("cannot write '{}' as OpenEXR: {}", path, e.what()));
    }
    write_file_atomically(path, stream.bytes());
}

render::Framebuffer read_exr(const std::string& path) {
    const std::string bytes = read_whole_file(path);
    if (bytes.size() < 4 || !Imf::isImfMagic(bytes.data())) {
        throw FormatError(path, std::nullopt, std::nullopt,
                          "not an OpenEXR file (it does not start with the EXR magic number)");
    }
    render::Framebuffer fb;
    try {
        MemoryIStream stream(path, bytes);
        Imf::InputFile file(stream);
        const Imf::Header& header = file.header();
        const Imath::Box2i window = header.dataWindow();
        const std::int64_t width = std::int64_t{window.max.x} - window.min.x + 1;
        const std::int64_t height = std::int64_t{window.max.y} - window.min.y + 1;
        if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide ||
            width * height > kMaxPixels) {
            throw FormatError(
                path, std::nullopt, std::nullopt,
                fmt::format("unsupported data window of {} x {} pixels", width, height));
        }
        check_channels(path, header.channels());
        if (const auto* d = header.findTypedAttribute<Imf::FloatAttribute>(kSceneDiagonal)) {
            fb.scene_diagonal = d->value();
        }

        fb.resize(static_cast<int>(width), static_cast<int>(height));
        const auto n = fb.pixel_count();
        std::vector<std::uint32_t> id_lo(n);
        std::vector<std::uint32_t> id_hi(n);
        const auto slices = framebuffer_slices(fb.rgba.data(), fb.depth.data(), fb.object.data(),
                                               id_lo.data(), id_hi.data(), window);
        file.setFrameBuffer(slices);
        file.readPixels(window.min.y, window.max.y);
        for (std::size_t i = 0; i < n; ++i) {
            fb.id[i] = (std::uint64_t{id_hi[i]} << 32) | id_lo[i];
        }
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        throw FormatError(path, std::nullopt, std::nullopt,
                          fmt::format("damaged OpenEXR file: {}", e.what()));
    }
    return fb;
}

}  // namespace granary::image
