// libFuzzer target: any text given to the store's manifest parser either throws a
// granary::Error or gives a manifest that keeps the promises readers rely on (chunks cover the
// steps in order, every step placed in its chunk, topologies and attributes in range), and that
// writes back to JSON which parses to the same manifest. A broken promise aborts: a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>

#include "core/error.h"
#include "formats/store/manifest.h"

namespace {

using granary::store::Manifest;

[[noreturn]] void broken(const char* promise) {
    std::fprintf(stderr, "manifest accepted that breaks: %s\n", promise);
    std::abort();
}

void check(const Manifest& m) {
    std::uint64_t next = 0;
    for (const auto& c : m.chunks) {
        if (c.first_step != next || c.steps == 0 ||
            c.steps > std::numeric_limits<std::uint64_t>::max() - next) {
            broken("chunks start where the previous one ends and hold steps");
        }
        next += c.steps;
        if (c.file.empty() || c.file.front() == '/' || c.file.find("..") != std::string::npos) {
            broken("chunk files lie inside the store");
        }
    }
    if (next != m.steps.size()) {
        broken("the chunks hold exactly the steps listed");
    }
    for (std::size_t i = 0; i < m.steps.size(); ++i) {
        const auto& s = m.steps[i];
        if (s.chunk >= m.chunks.size() || s.index >= m.chunks[s.chunk].steps ||
            m.chunks[s.chunk].first_step + s.index != i) {
            broken("every step is placed in its chunk");
        }
        if (s.particles > m.chunks[s.chunk].rows) {
            broken("a step has no more particles than its chunk has rows");
        }
        if (s.topology < -1 || s.topology >= static_cast<std::int64_t>(m.topologies.size())) {
            broken("a step's topology is listed");
        }
    }
    for (const auto& t : m.topologies) {
        if (t.chunk >= m.chunks.size() || t.index >= m.chunks[t.chunk].steps) {
            broken("a topology's chunk and step are listed");
        }
    }
    if (m.attributes.empty() || m.attributes[0].name != "position" ||
        m.attributes[0].components != 3 ||
        m.attributes[0].type != granary::store::ValueType::float32) {
        broken("the first attribute is position, float32 x 3");
    }
    for (const auto& a : m.attributes) {
        if (a.components < 1 || a.components > 16) {
            broken("attributes have 1 to 16 components");
        }
    }
    if (m.brick_rows == 0 || m.steps_per_chunk == 0) {
        broken("brick rows and steps per chunk are positive");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    Manifest m;
    try {
        m = granary::store::manifest_from_json(text, "/nonexistent/fuzz.granary/manifest.json");
    } catch (const granary::Error&) {
        return 0;
    }
    check(m);
    // What a reader accepted, a writer (append) writes back: it must parse again, the same.
    const auto written = granary::store::manifest_to_json(m);
    Manifest again;
    try {
        again = granary::store::manifest_from_json(written, "rewritten manifest.json");
    } catch (const granary::Error& e) {
        std::fprintf(stderr, "an accepted manifest, written back, is refused: %s\n", e.what());
        std::abort();
    }
    if (granary::store::manifest_to_json(again) != written) {
        broken("a manifest written back parses to the same manifest");
    }
    return 0;
}
