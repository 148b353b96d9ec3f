#include "filters/pathlines/pathlines.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"
#include "core/progress.h"

namespace granary::filters {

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
    const std::size_t last = request.last_step.value_or(store.step_count() - 1);
    if (request.first_step > last || last >= store.step_count() || request.every == 0) {
        throw ValueError(fmt::format("steps {}:{} (every {}) do not fit the store's {} steps",
                                     request.first_step, last, request.every, store.step_count()));
    }
    const auto ids = select_particles(store, request);
    const auto names = store.attribute_names(request.attributes);
    std::vector<int> components;
    std::size_t floats_per_sample = 3;
    for (const auto& n : names) {
        components.push_back(store.manifest().attribute(n)->components);
        floats_per_sample += static_cast<std::size_t>(components.back());
    }
    const auto& steps = store.manifest().steps;
    std::vector<std::size_t> wanted;  // the sampled steps, relative to first_step
    for (std::size_t s = request.first_step; s <= last; s += request.every) {
        wanted.push_back(s - request.first_step);
    }
    const std::size_t span = last - request.first_step + 1;
    const std::size_t bytes_per_particle = span * (4 * floats_per_sample + 1);
    const std::size_t batch = std::max<std::size_t>(
        1, request.batch_bytes / std::max<std::size_t>(1, bytes_per_particle));

    PathlineSummary summary;
    summary.particles = ids.size();
    sink.begin(names, components);
    ProgressBar bar("pathlines", ids.size(), progress);
    // Every step of the range and its time, for lines passed on as views of the trajectories.
    std::vector<std::size_t> all_steps;
    std::vector<double> all_times;
    for (std::size_t s = request.first_step; s <= last; ++s) {
        all_steps.push_back(s);
        all_times.push_back(steps[s].time);
    }
    std::vector<std::size_t> line_steps;
    std::vector<double> line_times;
    std::vector<float> line_xyz;
    std::vector<std::vector<float>> line_values(names.size());
    for (std::size_t b0 = 0; b0 < ids.size(); b0 += batch) {
        const auto count = std::min(batch, ids.size() - b0);
        const auto t = store.read_trajectories(std::span(ids).subspan(b0, count),
                                               request.first_step, last, names);
        ++summary.batches;
        for (std::size_t p = 0; p < t.ids.size(); ++p) {
            // Runs of consecutive sampled steps where the particle is present.
            std::size_t k = 0;
            while (k < wanted.size()) {
                while (k < wanted.size() && t.present[t.at(p, wanted[k])] == 0) {
                    ++k;
                }
                line_steps.clear();
                line_times.clear();
                line_xyz.clear();
                for (auto& v : line_values) {
                    v.clear();
                }
                const std::size_t run_start = k;
                for (; k < wanted.size() && t.present[t.at(p, wanted[k])] != 0; ++k) {
                    if (request.every == 1) {
                        continue;  // the run is adjacent in `t`: passed on below without a copy
                    }
                    const std::size_t at = t.at(p, wanted[k]);
                    const std::size_t step = request.first_step + wanted[k];
                    line_steps.push_back(step);
                    line_times.push_back(steps[step].time);
                    line_xyz.insert(line_xyz.end(), t.position.begin() + 3 * at,
                                    t.position.begin() + 3 * at + 3);
                    for (std::size_t a = 0; a < names.size(); ++a) {
                        const auto nc = static_cast<std::size_t>(components[a]);
                        line_values[a].insert(line_values[a].end(),
                                              t.attributes[a].begin() + nc * at,
                                              t.attributes[a].begin() + nc * (at + 1));
                    }
                }
                if (k == run_start) {
                    continue;
                }
                if (request.every == 1) {
                    const std::size_t n = k - run_start;
                    const std::size_t at = t.at(p, wanted[run_start]);
                    Pathline line;
                    line.id = t.ids[p];
                    line.steps = std::span(all_steps).subspan(wanted[run_start], n);
                    line.times = std::span(all_times).subspan(wanted[run_start], n);
                    line.xyz = std::span(t.position).subspan(3 * at, 3 * n);
                    for (std::size_t a = 0; a < names.size(); ++a) {
                        const auto nc = static_cast<std::size_t>(components[a]);
                        line.values.push_back(std::span(t.attributes[a]).subspan(nc * at, nc * n));
                    }
                    sink.line(line);
                    ++summary.lines;
                    summary.samples += n;
                    continue;
                }
                if (line_steps.empty()) {
                    continue;
                }
                Pathline line;
                line.id = t.ids[p];
                line.steps = line_steps;
                line.times = line_times;
                line.xyz = line_xyz;
                for (const auto& v : line_values) {
                    line.values.emplace_back(v);
                }
                sink.line(line);
                ++summary.lines;
                summary.samples += line_steps.size();
            }
        }
        bar.advance(count);
    }
    sink.finish();
    bar.finish();
    return summary;
}

}  // namespace granary::filters
