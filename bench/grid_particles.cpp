#include "bench/grid_particles.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "formats/store/store_reader.h"
#include "formats/store/store_writer.h"

namespace granary::bench {
namespace {

namespace fs = std::filesystem;

constexpr double kDt = 0.01;         // s between steps: a particle moves ~1 mm a step
constexpr double kSpeed = 0.1;       // m/s, standard deviation of each velocity component
constexpr double kDensity = 2500.0;  // kg/m³, `granary grid`'s default grain density
constexpr float kRadiusLo = 2e-3F;   // m
constexpr float kRadiusHi = 3e-3F;

std::string generator_of(const WalkRun& run) {
    return fmt::format("grid_bench random walk: {} particles, {} steps, seed {}", run.particles,
                       run.steps, run.seed);
}

store::Manifest header(const WalkRun& run) {
    store::Manifest m;
    m.generator = generator_of(run);
    m.ids.source = "file";
    for (const auto& [name, components] :
         {std::pair{"position", 3}, std::pair{"radius", 1}, std::pair{"velocity", 3}}) {
        store::AttributeInfo a;
        a.name = name;
        a.components = components;
        m.attributes.push_back(a);
    }
    return m;
}

// Folds x back into [0, 1] as a walker reflected by the box's walls.
float reflect(float x) {
    if (x < 0.0F) {
        return -x;
    }
    return x > 1.0F ? 2.0F - x : x;
}

// The walk's state: step 0 uniform in the box; each later step moves every particle by its
// velocity of the step before and draws new velocities (a random walk at 0.1 m/s).
class Walk {
  public:
    explicit Walk(const WalkRun& run) : rng_(run.seed) {
        std::uniform_real_distribution<float> unit(0.0F, 1.0F);
        std::uniform_real_distribution<float> radius(kRadiusLo, kRadiusHi);
        step_.attributes.resize(2);
        step_.ids.resize(run.particles);
        step_.position.resize(3 * run.particles);
        step_.attributes[0].resize(run.particles);
        step_.attributes[1].resize(3 * run.particles);
        for (std::size_t i = 0; i < run.particles; ++i) {
            step_.ids[i] = 1 + i;
            for (int a = 0; a < 3; ++a) {
                step_.position[3 * i + a] = unit(rng_);
            }
            step_.attributes[0][i] = radius(rng_);
        }
        draw_velocities();
    }
    [[nodiscard]] const store::ParticleStep& step() const { return step_; }
    void advance() {
        for (std::size_t k = 0; k < step_.position.size(); ++k) {
            step_.position[k] =
                reflect(step_.position[k] + static_cast<float>(kDt) * step_.attributes[1][k]);
        }
        step_.time += kDt;
        draw_velocities();
    }

  private:
    void draw_velocities() {
        std::normal_distribution<float> v(0.0F, static_cast<float>(kSpeed));
        for (auto& c : step_.attributes[1]) {
            c = v(rng_);
        }
    }
    std::mt19937_64 rng_;
    store::ParticleStep step_;
};

bool written_from(const fs::path& path, const WalkRun& run) {
    if (!fs::exists(path / store::kManifestName)) {
        return false;
    }
    try {
        const auto s = store::Store::open(path);
        return s.manifest().generator == generator_of(run) && s.step_count() == run.steps;
    } catch (const std::exception&) {
        return false;  // a store left half-written by a killed run is written again
    }
}

}  // namespace

bool ensure_walk_store(const fs::path& path, const WalkRun& run) {
    if (written_from(path, run)) {
        return false;
    }
    fs::remove_all(path);
    fs::create_directories(path.parent_path());
    const store::StoreOptions options;
    store::StoreWriter writer(path, header(run), options, false);
    writer.predict_positions_from("velocity");
    Walk walk(run);
    store::StepContent content;
    for (std::size_t first = 0; first < run.steps; first += options.steps_per_chunk) {
        const std::size_t number = writer.next_chunk();
        auto builder = writer.start_chunk(number);
        const std::size_t end = std::min(run.steps, first + options.steps_per_chunk);
        for (std::size_t s = first; s < end; ++s) {
            if (s > 0) {
                walk.advance();
            }
            content.particles = walk.step();
            builder.add(content, false);
        }
        writer.commit(writer.finish_chunk(number, std::move(builder)));
    }
    writer.finish();
    return true;
}

BaselineParticles read_baseline_particles(const fs::path& path, std::size_t step) {
    const auto s = store::Store::open(path);
    const auto p = s.read_step(step, {"radius", "velocity"});
    BaselineParticles out;
    out.position = p.position;
    out.velocity = p.attributes[1];
    out.mass.resize(p.count());
    for (std::size_t i = 0; i < p.count(); ++i) {
        const double r = p.attributes[0][i];
        out.mass[i] = static_cast<float>(kDensity * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    }
    return out;
}

}  // namespace granary::bench
