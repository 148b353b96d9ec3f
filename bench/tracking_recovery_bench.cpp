// How many of a run's true frame-to-frame particle links `granary convert --ids track` recovers
// (docs/performance.md, "Tracking: links recovered against frame interval"). Reads every step of
// an EnSight run whose particles' identities are known (the files' measured or node ids, or a
// per-particle variable such as id_n), hides them, tracks the particles with ParticleTracker
// exactly as convert does (the same particles, the same attributes through tracker_input, the
// default TrackerOptions) and scores the tracked IDs against the true ones with LinkScorer.
// Prints the recovery, what the tracker said of itself (ambiguous links, expected wrong links)
// against the truth, how far particles moved per frame and the tracker's time per step.
// bench/tracking_vs_interval.sh runs it over frame intervals. Not run by CI.
//
//   tracking_recovery_bench CASE --truth file|VARIABLE [--particles PART]
//                           [--track-fraction F] [--json]
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "bench/bench_main.h"
#include "bench/bench_timing.h"
#include "converters/id_source.h"
#include "converters/particle_part.h"
#include "converters/step_reader.h"
#include "converters/tracking/link_recovery.h"
#include "converters/tracking/particle_tracker.h"
#include "formats/ensight/ensight_run.h"

namespace fs = std::filesystem;
using namespace granary;

namespace {

using namespace granary::bench;  // Clock, seconds_since, median

struct Settings {
    fs::path case_file;
    std::string truth;      // "file" or a variable's name
    std::string particles;  // --particles, as convert takes it
    tracking::TrackerOptions tracker;
    bool json = false;
};

// What the run offers and how convert would read it: the particle part (or measured data), and
// the attributes the tracker is given (convert's layout with the truth variable taken out).
struct Plan {
    std::optional<convert::ParticlePart> part;
    bool truth_is_file = true;
    std::vector<std::string> names;
    std::vector<int> components;
};

Plan plan_of(const ensight::EnsightRun& run, const Settings& s) {
    Plan plan;
    const bool measured = run.definition().measured.has_value();
    std::optional<ensight::Geometry> first;
    if (!measured || !s.particles.empty()) {
        first = run.load(0, {true, false, {}, false}).geometry;
        if (!first) {
            throw std::runtime_error("the run has neither measured data nor a geometry");
        }
        plan.part = convert::choose_particle_part(*first, s.particles, measured);
    }
    plan.truth_is_file = s.truth == "file";
    const convert::IdOffer offer{&run.definition(), plan.part.has_value(),
                                 first && first->node_ids == ensight::IdMode::given};
    // Checks that the truth exists where the particles are, with convert's messages.
    const auto choice = convert::choose_ids(
        plan.truth_is_file ? convert::IdSource::file : convert::IdSource::variable,
        plan.truth_is_file ? std::string() : s.truth, offer);
    if (plan.truth_is_file && plan.part && !offer.node_ids_given) {
        throw std::runtime_error("--truth file: the particle part has no 'node id given'");
    }
    // With the truth as the ID variable the layout leaves it out, so the tracker never sees it.
    const auto layout = convert::layout_of(run, choice, plan.part.has_value(), false, {});
    for (std::size_t a = 1; a < layout.attributes.size(); ++a) {
        plan.names.push_back(layout.attributes[a].name);
        plan.components.push_back(layout.attributes[a].components);
    }
    return plan;
}

// One step's particles as the tracker and the scorer see them.
struct Step {
    std::vector<float> xyz;
    std::vector<std::vector<float>> values;  // per plan.names
    std::vector<std::int64_t> truth;
};

std::int64_t whole(float v, std::size_t step, std::size_t i) {
    const double r = std::round(static_cast<double>(v));
    if (r != static_cast<double>(v)) {
        throw std::runtime_error("step " + std::to_string(step) + ": true ID " + std::to_string(v) +
                                 " of particle " + std::to_string(i) + " is not a whole number");
    }
    return static_cast<std::int64_t>(r);
}

class StepSource {
  public:
    StepSource(const ensight::EnsightRun& run, const Plan& plan, const Settings& s)
        : run_(run), plan_(plan), settings_(s) {}

    void read(std::size_t step, Step& out) {
        const bool geometry = plan_.part.has_value();
        run_.load_into(step, {geometry, !geometry, {}, true}, data_);
        out.values.assign(plan_.names.size(), {});
        out.truth.clear();
        if (plan_.part) {
            if (!data_.geometry) {
                throw std::runtime_error("step " + std::to_string(step) + ": no geometry");
            }
            const auto k = convert::find_particle_part(*data_.geometry, *plan_.part, step);
            gathered_.gather(data_.geometry->parts[k]);
            out.xyz = gathered_.xyz();
            for (std::size_t a = 0; a < plan_.names.size(); ++a) {
                if (const auto* v = data_.find_variable(plan_.names[a])) {
                    gathered_.values(*v, k, out.values[a]);
                }
            }
            if (plan_.truth_is_file) {
                out.truth.assign(gathered_.node_ids().begin(), gathered_.node_ids().end());
            } else {
                gathered_.values(truth_variable(step), k, scratch_);
                to_ids(step, out.truth);
            }
        } else {
            const auto& m = *data_.particles;
            out.xyz = m.xyz;
            for (std::size_t a = 0; a < plan_.names.size(); ++a) {
                if (const auto* v = data_.find_variable(plan_.names[a])) {
                    out.values[a] = v->particle_values;
                }
            }
            if (plan_.truth_is_file) {
                out.truth.assign(m.ids.begin(), m.ids.end());
            } else {
                scratch_ = truth_variable(step).particle_values;
                to_ids(step, out.truth);
            }
        }
        if (out.truth.size() != out.xyz.size() / 3) {
            throw std::runtime_error("step " + std::to_string(step) + ": " +
                                     std::to_string(out.truth.size()) + " true IDs for " +
                                     std::to_string(out.xyz.size() / 3) + " particles");
        }
    }

  private:
    const ensight::VariableData& truth_variable(std::size_t step) const {
        const auto* v = data_.find_variable(settings_.truth);
        if (v == nullptr || v->components != 1) {
            throw std::runtime_error("step " + std::to_string(step) + ": no scalar '" +
                                     settings_.truth + "'");
        }
        return *v;
    }
    void to_ids(std::size_t step, std::vector<std::int64_t>& ids) const {
        ids.resize(scratch_.size());
        for (std::size_t i = 0; i < scratch_.size(); ++i) {
            ids[i] = whole(scratch_[i], step, i);
        }
    }

    const ensight::EnsightRun& run_;
    const Plan& plan_;
    const Settings& settings_;
    ensight::StepData data_;
    convert::PartParticles gathered_;
    std::vector<float> scratch_;
};

// How far the true particles moved between frames, and how far the tracker's trapezoid
// prediction (x0 + v0·dt/2 against x1 − v1·dt/2) missed, each in the previous frame's radius.
struct Motion {
    std::vector<double> displacement;  // in median radii (metres without radii)
    std::vector<double> miss;          // in the particle's own radius; empty without both
    double median_radius = 0.0;
};

struct Previous {
    std::unordered_map<std::int64_t, std::size_t> at;
    std::vector<float> xyz;
    std::vector<float> velocity;
    std::vector<float> radius;
};

void measure_motion(const Step& now, const tracking::StepParticles& sp, double dt, Previous& before,
                    Motion& m) {
    if (m.median_radius == 0.0 && !sp.radius.empty()) {
        std::vector<double> r(sp.radius.begin(), sp.radius.end());
        m.median_radius = median(r);
    }
    const double scale = m.median_radius > 0.0 ? m.median_radius : 1.0;
    const bool predict = !sp.velocity.empty() && !before.velocity.empty() && !before.radius.empty();
    for (std::size_t i = 0; i < now.truth.size() && !before.at.empty(); ++i) {
        const auto it = before.at.find(now.truth[i]);
        if (it == before.at.end()) {
            continue;
        }
        const std::size_t j = it->second;
        double d2 = 0.0;
        double miss2 = 0.0;
        for (std::size_t c = 0; c < 3; ++c) {
            const double x1 = sp.xyz[3 * i + c];
            const double x0 = before.xyz[3 * j + c];
            d2 += (x1 - x0) * (x1 - x0);
            if (predict) {
                const double e = (x1 - 0.5 * dt * sp.velocity[3 * i + c]) -
                                 (x0 + 0.5 * dt * before.velocity[3 * j + c]);
                miss2 += e * e;
            }
        }
        m.displacement.push_back(std::sqrt(d2) / scale);
        if (predict) {
            m.miss.push_back(std::sqrt(miss2) / before.radius[j]);
        }
    }
    before.at.clear();
    for (std::size_t i = 0; i < now.truth.size(); ++i) {
        before.at[now.truth[i]] = i;
    }
    before.xyz.assign(sp.xyz.begin(), sp.xyz.end());
    before.velocity.assign(sp.velocity.begin(), sp.velocity.end());
    before.radius.assign(sp.radius.begin(), sp.radius.end());
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) {
        return std::nan("");
    }
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

struct Report {
    std::size_t particles_first = 0;
    std::size_t particles_max = 0;
    std::size_t steps = 0;
    double dt_min = 0.0;
    double dt_max = 0.0;
    tracking::LinkRecovery truth;
    tracking::TrackingStats tracker;
    Motion motion;
    std::vector<double> seconds;  // tracker.next per step
    double search_fraction = 0.0;
    std::size_t worst_step = 0;  // the step with the most false links
    std::size_t worst_false = 0;
};

std::string number(double v, const char* format) {
    if (std::isnan(v)) {
        return "null";
    }
    char b[64];
    std::snprintf(b, sizeof b, format, v);
    return b;
}

void print(const Report& r, const Settings& s, bool json) {
    const auto& t = r.truth;
    const auto& k = r.tracker;
    const std::size_t tracker_born = k.born - r.particles_first;  // the first step's are not born
    const double true_accuracy =
        k.linked == 0 ? 1.0
                      : 1.0 - static_cast<double>(t.false_links) / static_cast<double>(k.linked);
    const double disp_max =
        r.motion.displacement.empty()
            ? std::nan("")
            : *std::max_element(r.motion.displacement.begin(), r.motion.displacement.end());
    const double disp_p99 = quantile(r.motion.displacement, 0.99);
    const double miss_max = r.motion.miss.empty()
                                ? std::nan("")
                                : *std::max_element(r.motion.miss.begin(), r.motion.miss.end());
    const auto over_gate =
        static_cast<std::size_t>(std::count_if(r.motion.miss.begin(), r.motion.miss.end(),
                                               [&](double m) { return m > r.search_fraction; }));
    double mean_s = 0.0;
    for (const double x : r.seconds) {
        mean_s += x / static_cast<double>(r.seconds.size());
    }
    const double max_s =
        r.seconds.empty() ? 0.0 : *std::max_element(r.seconds.begin(), r.seconds.end());
    const double median_s = r.seconds.empty() ? 0.0 : median(r.seconds);
    // r.seconds[0] is step 1's link.
    const auto slowest = static_cast<std::size_t>(
        std::max_element(r.seconds.begin(), r.seconds.end()) - r.seconds.begin() + 1);
    if (json) {
        std::printf(
            "{\"case\": \"%s\", \"truth\": \"%s\", \"particles\": %zu, \"particles_max\": %zu, "
            "\"steps\": %zu, \"dt_min\": %s, \"dt_max\": %s, \"median_radius\": %s, "
            "\"displacement_max_radii\": %s, \"displacement_p99_radii\": %s, "
            "\"prediction_miss_max_radii\": %s, \"prediction_miss_over_gate\": %zu, "
            "\"search_fraction\": %s, \"true_links\": %zu, \"recovered\": %zu, \"rate\": %s, "
            "\"false_links\": %zu, \"true_born\": %zu, \"true_ended\": %zu, \"linked\": %zu, "
            "\"tracker_born\": %zu, \"tracker_ended\": %zu, \"ambiguous\": %zu, "
            "\"velocity_jumps\": %zu, \"expected_wrong\": %s, \"estimated_accuracy\": %s, "
            "\"true_accuracy\": %s, \"worst_step\": %zu, \"worst_step_false_links\": %zu, "
            "\"tracker_seconds_per_step_mean\": %s, \"tracker_seconds_per_step_median\": %s, "
            "\"tracker_seconds_per_step_max\": %s, \"slowest_step\": %zu}\n",
            s.case_file.string().c_str(), s.truth.c_str(), r.particles_first, r.particles_max,
            r.steps, number(r.dt_min, "%.9g").c_str(), number(r.dt_max, "%.9g").c_str(),
            number(r.motion.median_radius, "%.9g").c_str(), number(disp_max, "%.4g").c_str(),
            number(disp_p99, "%.4g").c_str(), number(miss_max, "%.4g").c_str(), over_gate,
            number(r.search_fraction, "%g").c_str(), t.true_links, t.recovered,
            number(t.rate(), "%.9f").c_str(), t.false_links, t.true_born, t.true_ended, k.linked,
            tracker_born, k.ended, k.ambiguous, k.velocity_jumps,
            number(k.expected_wrong, "%.6g").c_str(),
            number(k.estimated_accuracy(), "%.9f").c_str(), number(true_accuracy, "%.9f").c_str(),
            r.worst_step, r.worst_false, number(mean_s, "%.6g").c_str(),
            number(median_s, "%.6g").c_str(), number(max_s, "%.6g").c_str(), slowest);
        return;
    }
    std::printf("run                %s (truth: %s)\n", s.case_file.string().c_str(),
                s.truth.c_str());
    std::printf("particles          %zu in the first step, at most %zu\n", r.particles_first,
                r.particles_max);
    std::printf("steps              %zu, frame interval %.6g s", r.steps, r.dt_min);
    if (r.dt_max > r.dt_min * (1.0 + 1e-6)) {
        std::printf(" .. %.6g s", r.dt_max);
    }
    std::printf("\n");
    if (r.motion.median_radius > 0.0) {
        std::printf(
            "displacement       largest %.2f median radii per frame (99th percentile %.2f;"
            " median radius %.4g)\n",
            disp_max, disp_p99, r.motion.median_radius);
    } else {
        std::printf("displacement       largest %.4g (99th percentile %.4g; no radii)\n", disp_max,
                    disp_p99);
    }
    if (!r.motion.miss.empty()) {
        std::printf(
            "prediction miss    largest %.2f own radii; %zu links beyond the %g-radius "
            "gate\n",
            miss_max, over_gate, r.search_fraction);
    }
    std::printf("true links         %zu\n", t.true_links);
    std::printf("recovered          %zu (%.4f %%)\n", t.recovered, 100.0 * t.rate());
    if (r.worst_false > 0) {
        std::printf("false links        %zu (most in one step: %zu, at step %zu)\n", t.false_links,
                    r.worst_false, r.worst_step);
    } else {
        std::printf("false links        0\n");
    }
    std::printf("born / ended       true %zu / %zu, tracker %zu / %zu\n", t.true_born, t.true_ended,
                tracker_born, k.ended);
    std::printf("links made         %zu (%zu by a velocity jump), %zu ambiguous\n", k.linked,
                k.velocity_jumps, k.ambiguous);
    std::printf("accuracy           estimated %.6f (expected wrong %.2f), true %.6f\n",
                k.estimated_accuracy(), k.expected_wrong, true_accuracy);
    std::printf("tracker time       %.2f ms per step (median %.2f, slowest %.2f at step %zu)\n",
                1e3 * mean_s, 1e3 * median_s, 1e3 * max_s, slowest);
}

int run_bench(int argc, char** argv) {
    Settings s;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--truth") {
            s.truth = option_value(argc, argv, i);
        } else if (a == "--particles") {
            s.particles = option_value(argc, argv, i);
        } else if (a == "--track-fraction") {
            s.tracker.search_fraction = std::stod(option_value(argc, argv, i));
        } else if (a == "--json") {
            s.json = true;
        } else if (s.case_file.empty() && !a.starts_with("--")) {
            s.case_file = a;
        } else {
            s.case_file.clear();
            break;
        }
    }
    if (s.case_file.empty() || s.truth.empty()) {
        std::fprintf(stderr,
                     "usage: tracking_recovery_bench CASE --truth file|VARIABLE "
                     "[--particles PART] [--track-fraction F] [--json]\n");
        return 2;
    }
    const auto run = ensight::EnsightRun::open(s.case_file);
    const auto plan = plan_of(run, s);
    StepSource source(run, plan, s);
    tracking::ParticleTracker tracker(s.tracker);
    tracking::LinkScorer scorer;
    Report r;
    r.search_fraction = s.tracker.search_fraction;
    r.steps = run.step_count();
    Step step;
    std::vector<float> scratch;
    Previous before;
    for (std::size_t k = 0; k < run.step_count(); ++k) {
        source.read(k, step);
        const auto sp =
            convert::tracker_input(step.xyz, plan.names, plan.components, step.values, scratch);
        const double dt = k > 0 ? run.times()[k] - run.times()[k - 1] : 0.0;
        if (k == 1) {
            r.dt_min = r.dt_max = dt;
        } else if (k > 1) {
            r.dt_min = std::min(r.dt_min, dt);
            r.dt_max = std::max(r.dt_max, dt);
        }
        const auto start = Clock::now();
        const auto ids = tracker.next(sp, dt);
        r.seconds.push_back(seconds_since(start));
        const auto false_before = scorer.result().false_links;
        scorer.add_step(step.truth, ids);
        if (scorer.result().false_links - false_before > r.worst_false) {
            r.worst_false = scorer.result().false_links - false_before;
            r.worst_step = k;
        }
        measure_motion(step, sp, dt, before, r.motion);
        if (k == 0) {
            r.particles_first = step.truth.size();
        }
        r.particles_max = std::max(r.particles_max, step.truth.size());
    }
    r.truth = scorer.result();
    r.tracker = tracker.stats();
    if (!r.seconds.empty()) {
        r.seconds.erase(r.seconds.begin());  // the first step only numbers the particles
    }
    print(r, s, s.json);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return granary::bench::run_guarded("tracking_recovery_bench", run_bench, argc, argv);
}
