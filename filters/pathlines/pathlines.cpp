#include "filters/pathlines/pathlines.h"

#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "core/error.h"
#include "core/progress.h"

namespace granary::filters {
namespace {

// What every batch needs: the steps sampled, the attributes, the batch size.
struct Plan {
    std::size_t first = 0;
    std::size_t last = 0;
    std::size_t every = 1;
    std::vector<std::size_t> wanted;  // the sampled steps, relative to first
    std::vector<std::string> names;
    std::vector<int> components;
    std::size_t batch = 1;  // particles per read
    // Every step of the range and its time, for lines passed on as views of the trajectories.
    std::vector<std::size_t> all_steps;
    std::vector<double> all_times;
};

Plan make_plan(const store::Store& store, const PathlineRequest& request) {
    Plan plan;
    plan.first = request.first_step;
    plan.last = request.last_step.value_or(store.step_count() - 1);
    plan.every = request.every;
    if (plan.first > plan.last || plan.last >= store.step_count() || plan.every == 0) {
        throw ValueError(fmt::format("steps {}:{} (every {}) do not fit the store's {} steps",
                                     plan.first, plan.last, plan.every, store.step_count()));
    }
    plan.names = store.attribute_names(request.attributes);
    std::size_t floats_per_sample = 3;
    for (const auto& n : plan.names) {
        plan.components.push_back(store.manifest().attribute(n)->components);
        floats_per_sample += static_cast<std::size_t>(plan.components.back());
    }
    for (std::size_t s = plan.first; s <= plan.last; s += plan.every) {
        plan.wanted.push_back(s - plan.first);
    }
    for (std::size_t s = plan.first; s <= plan.last; ++s) {
        plan.all_steps.push_back(s);
        plan.all_times.push_back(store.manifest().steps[s].time);
    }
    const std::size_t span = plan.last - plan.first + 1;
    const std::size_t bytes_per_particle = span * (4 * floats_per_sample + 1);
    plan.batch = std::max<std::size_t>(
        1, request.batch_bytes / std::max<std::size_t>(1, bytes_per_particle));
    return plan;
}

store::Trajectories read_batch(const store::Store& store, const Plan& plan,
                               std::span<const std::uint64_t> ids, std::size_t b0) {
    const auto count = std::min(plan.batch, ids.size() - b0);
    return store.read_trajectories(ids.subspan(b0, count), plan.first, plan.last, plan.names);
}

std::uint64_t samples_in(const store::Trajectories& t, const Plan& plan) {
    std::uint64_t n = 0;
    for (std::size_t p = 0; p < t.ids.size(); ++p) {
        for (const std::size_t w : plan.wanted) {
            n += t.present[t.at(p, w)] != 0 ? 1 : 0;
        }
    }
    return n;
}

// The samples of every line together. For `all`, every particle present at a sampled step is
// selected, so the manifest's counts give it. Otherwise the presence must be read: a single
// batch is read here and kept in `first` for the lines; several are read once more.
std::uint64_t count_samples(const store::Store& store, const PathlineRequest& request,
                            const Plan& plan, std::span<const std::uint64_t> ids,
                            std::optional<store::Trajectories>& first) {
    std::uint64_t n = 0;
    if (request.all) {
        for (const std::size_t w : plan.wanted) {
            n += store.manifest().steps[plan.first + w].particles;
        }
        return n;
    }
    if (ids.size() <= plan.batch) {
        first = read_batch(store, plan, ids, 0);
        return samples_in(*first, plan);
    }
    for (std::size_t b0 = 0; b0 < ids.size(); b0 += plan.batch) {
        n += samples_in(read_batch(store, plan, ids, b0), plan);
    }
    return n;
}

// Cuts each particle's trajectory into runs of consecutive sampled steps where it is present
// and passes them on as lines: views into the trajectories when every step is sampled, copies
// gathered here otherwise.
class LineCutter {
  public:
    LineCutter(const Plan& plan, PathlineSink& sink, PathlineSummary& summary)
        : plan_(plan), sink_(sink), summary_(summary), values_(plan.names.size()) {}

    void cut(const store::Trajectories& t) {
        for (std::size_t p = 0; p < t.ids.size(); ++p) {
            std::size_t k = 0;
            while (k < plan_.wanted.size()) {
                while (k < plan_.wanted.size() && !present(t, p, k)) {
                    ++k;
                }
                const std::size_t start = k;
                while (k < plan_.wanted.size() && present(t, p, k)) {
                    ++k;
                }
                if (k > start) {
                    emit(t, p, start, k);
                }
            }
        }
    }

  private:
    [[nodiscard]] bool present(const store::Trajectories& t, std::size_t p, std::size_t k) const {
        return t.present[t.at(p, plan_.wanted[k])] != 0;
    }

    // Sampled steps [start, end) of particle p.
    void emit(const store::Trajectories& t, std::size_t p, std::size_t start, std::size_t end) {
        Pathline line;
        line.id = t.ids[p];
        if (plan_.every == 1) {
            const std::size_t n = end - start;
            const std::size_t at = t.at(p, plan_.wanted[start]);
            line.steps = std::span(plan_.all_steps).subspan(plan_.wanted[start], n);
            line.times = std::span(plan_.all_times).subspan(plan_.wanted[start], n);
            line.xyz = std::span(t.position).subspan(3 * at, 3 * n);
            for (std::size_t a = 0; a < plan_.names.size(); ++a) {
                const auto nc = static_cast<std::size_t>(plan_.components[a]);
                line.values.push_back(std::span(t.attributes[a]).subspan(nc * at, nc * n));
            }
        } else {
            gather(t, p, start, end, line);
        }
        sink_.line(line);
        ++summary_.lines;
        summary_.samples += line.steps.size();
    }

    void gather(const store::Trajectories& t, std::size_t p, std::size_t start, std::size_t end,
                Pathline& line) {
        steps_.clear();
        times_.clear();
        xyz_.clear();
        for (auto& v : values_) {
            v.clear();
        }
        for (std::size_t k = start; k < end; ++k) {
            const std::size_t at = t.at(p, plan_.wanted[k]);
            steps_.push_back(plan_.all_steps[plan_.wanted[k]]);
            times_.push_back(plan_.all_times[plan_.wanted[k]]);
            xyz_.insert(xyz_.end(), t.position.begin() + 3 * at, t.position.begin() + 3 * at + 3);
            for (std::size_t a = 0; a < plan_.names.size(); ++a) {
                const auto nc = static_cast<std::size_t>(plan_.components[a]);
                values_[a].insert(values_[a].end(), t.attributes[a].begin() + nc * at,
                                  t.attributes[a].begin() + nc * (at + 1));
            }
        }
        line.steps = steps_;
        line.times = times_;
        line.xyz = xyz_;
        for (const auto& v : values_) {
            line.values.emplace_back(v);
        }
    }

    const Plan& plan_;
    PathlineSink& sink_;
    PathlineSummary& summary_;
    std::vector<std::size_t> steps_;
    std::vector<double> times_;
    std::vector<float> xyz_;
    std::vector<std::vector<float>> values_;
};

}  // namespace

std::vector<std::uint64_t> select_particles(const store::Store& store,
                                            const PathlineRequest& request) {
    const std::size_t last = request.last_step.value_or(store.step_count() - 1);
    const int ways =
        (request.all ? 1 : 0) + (request.select_box ? 1 : 0) + (request.ids.empty() ? 0 : 1);
    if (ways != 1) {
        throw ValueError("choose the particles one way: IDs, all, or a box at a step");
    }
    std::vector<std::uint64_t> ids;
    if (request.all) {
        ids = store.particle_ids(request.first_step, last);
    } else if (request.select_box) {
        ids = store.read_step(request.select_step, {"position"}, request.select_box).ids;
    } else {
        ids = request.ids;
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    return ids;
}

PathlineSummary extract_pathlines(const store::Store& store, const PathlineRequest& request,
                                  PathlineSink& sink, bool progress) {
    if (store.step_count() == 0) {
        throw ValueError("the store has no steps");
    }
    const Plan plan = make_plan(store, request);
    const auto ids = select_particles(store, request);
    PathlineSummary summary;
    summary.particles = ids.size();
    std::optional<store::Trajectories> first;
    if (sink.needs_sample_count()) {
        sink.expect_samples(count_samples(store, request, plan, ids, first));
    }
    sink.begin(plan.names, plan.components);
    ProgressBar bar("pathlines", ids.size(), progress);
    LineCutter cutter(plan, sink, summary);
    for (std::size_t b0 = 0; b0 < ids.size(); b0 += plan.batch) {
        const auto t = b0 == 0 && first ? std::move(*first) : read_batch(store, plan, ids, b0);
        ++summary.batches;
        cutter.cut(t);
        bar.advance(t.ids.size());
    }
    sink.finish();
    bar.finish();
    return summary;
}

}  // namespace granary::filters
