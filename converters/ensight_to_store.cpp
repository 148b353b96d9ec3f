#include "converters/ensight_to_store.h"

#include <fmt/format.h>
#include <tbb/parallel_pipeline.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>

#include "converters/attribute_roles.h"
#include "converters/step_reader.h"
#include "core/error.h"
#include "core/log.h"
#include "core/pipeline_failure.h"
#include "core/progress.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/store_reader.h"

namespace granary::convert {
namespace {

using ensight::EnsightRun;

std::string dialect_name(ensight::Dialect d) {
    return d == ensight::Dialect::gold ? "ensight gold" : "ensight 6";
}

std::string encoding_name(ensight::Encoding e) {
    switch (e) {
        case ensight::Encoding::ascii:
            return "ascii";
        case ensight::Encoding::c_binary:
            return "c binary";
        case ensight::Encoding::fortran_binary:
            return "fortran binary";
    }
    return "unknown";
}

// What a conversion takes from the run: where the particles are, their IDs, the columns.
struct Plan {
    std::optional<ParticlePart> particles;
    IdChoice ids;
    VariableLayout layout;
};

Plan plan_of(const EnsightRun& run, const std::filesystem::path& case_file,
             const ConvertOptions& o) {
    const bool measured = run.definition().measured.has_value();
    Plan plan;
    std::optional<ensight::Geometry> first;
    if (!measured || !o.particles.empty()) {
        first = run.load(0, {true, false, {}, false}).geometry;
        if (!first) {
            throw ValueError(
                fmt::format("'{}' has neither measured (particle) data nor a "
                            "geometry whose parts could hold particles",
                            case_file.string()));
        }
        plan.particles = choose_particle_part(*first, o.particles, measured);
    }
    if (plan.particles && measured) {
        log::warn("the run's measured data is not converted: the particles are {}",
                  plan.particles->description());
    }
    const IdOffer offer{&run.definition(), plan.particles.has_value(),
                        first && first->node_ids == ensight::IdMode::given};
    plan.ids = choose_ids(o.ids, o.id_variable, offer);
    const bool other_parts = first && first->parts.size() > 1;
    plan.layout = layout_of(run, plan.ids, plan.particles.has_value(), other_parts, o.store);
    return plan;
}

store::Manifest new_header(const std::filesystem::path& case_file, const EnsightRun& run,
                           const Plan& plan) {
    store::Manifest header;
    header.generator = fmt::format("granary {}", GRANARY_VERSION);
    header.source.path = std::filesystem::absolute(case_file).string();
    header.source.format = dialect_name(run.definition().dialect);
    header.source.encoding = encoding_name(run.encoding());
    if (plan.particles) {
        header.particle_part =
            store::ParticlePartInfo{plan.particles->number, plan.particles->name};
    }
    header.ids.source = id_source_name(plan.ids.source);
    header.ids.variable = plan.ids.variable;
    header.attributes = plan.layout.attributes;
    header.part_variables = plan.layout.part_variables;
    return header;
}

// --append: the store must have been made from this run, the same way.
void check_same_columns(const store::Manifest& m, const Plan& plan, double precision) {
    if (precision > 0.0 && precision != m.attributes[0].precision) {
        throw ValueError(fmt::format("the store keeps positions {}, not to within {} m",
                                     m.attributes[0].precision > 0.0
                                         ? fmt::format("to within {} m", m.attributes[0].precision)
                                         : std::string("exactly"),
                                     precision));
    }
    if (m.ids.source != id_source_name(plan.ids.source)) {
        throw ValueError(fmt::format("the store's IDs come from '{}', not '{}'", m.ids.source,
                                     id_source_name(plan.ids.source)));
    }
    const auto number = plan.particles ? plan.particles->number : 0;
    if (m.particle_part.has_value() != plan.particles.has_value() ||
        (m.particle_part && m.particle_part->number != number)) {
        throw ValueError("the store's particles come from another part of the run than these");
    }
    const auto& want = plan.layout.attributes;
    if (m.attributes.size() != want.size()) {
        throw ValueError("the run's particle variables differ from the store's");
    }
    for (std::size_t a = 0; a < want.size(); ++a) {
        if (m.attributes[a].name != want[a].name ||
            m.attributes[a].components != want[a].components) {
            throw ValueError(fmt::format("the run's variable '{}' does not match the store's '{}'",
                                         want[a].name, m.attributes[a].name));
        }
    }
}

void check_same_times(const store::Manifest& m, const EnsightRun& run, std::size_t first_step) {
    if (first_step > run.step_count()) {
        throw ValueError(
            fmt::format("the store has {} steps, the run only {}", first_step, run.step_count()));
    }
    for (std::size_t s = 0; s < first_step; ++s) {
        if (std::abs(m.steps[s].time - run.times()[s]) >
            1e-9 * std::max(1.0, std::abs(run.times()[s]))) {
            throw ValueError(
                fmt::format("step {}: the store's time {} is not the run's {}: not the same run", s,
                            m.steps[s].time, run.times()[s]));
        }
    }
}

// One step on its way through the pipeline; the StepContents cycle through a pool, so that after
// the first few steps every array is read into memory touched before (a first touch costs a
// page fault per 4 kB, several times the copy itself on the machines we measured).
struct StepToken {
    std::size_t step = 0;
    std::unique_ptr<store::StepContent> content;
    bool topology_here = false;
    std::optional<store::BuiltChunk> built;  // when this step ends its chunk
};

class ContentPool {
  public:
    std::unique_ptr<store::StepContent> take() {
        std::lock_guard lock(mutex_);
        if (free_.empty()) {
            return std::make_unique<store::StepContent>();
        }
        auto c = std::move(free_.back());
        free_.pop_back();
        return c;
    }
    void give(std::unique_ptr<store::StepContent> c) {
        std::lock_guard lock(mutex_);
        free_.push_back(std::move(c));
    }

  private:
    std::mutex mutex_;
    std::vector<std::unique_ptr<store::StepContent>> free_;
};

// Adds each step to the chunk being built as soon as it is read, so that reading the next
// step overlaps with encoding and writing this one; a chunk ends after steps_per_chunk steps.
class ChunkSink {
  public:
    ChunkSink(const store::StoreWriter& writer, std::size_t last_step)
        : writer_(writer),
          per_chunk_(writer.manifest().steps_per_chunk),
          last_step_(last_step),
          next_chunk_(writer.next_chunk()) {}

    void add(StepToken& t) {
        if (!builder_) {
            number_ = next_chunk_++;
            builder_.emplace(writer_.start_chunk(number_));
        }
        builder_->add(*t.content, t.topology_here);
        if (builder_->steps() == per_chunk_ || t.step == last_step_) {
            t.built = writer_.finish_chunk(number_, std::move(*builder_));
            builder_.reset();
        }
    }

  private:
    const store::StoreWriter& writer_;
    std::size_t per_chunk_;
    std::size_t last_step_;
    std::size_t next_chunk_;
    std::size_t number_ = 0;
    std::optional<store::ChunkBuilder> builder_;
};

void write_steps(const EnsightRun& run, StepReader& reader, store::StoreWriter& writer,
                 std::size_t first_step, const ConvertOptions& o, ConvertSummary& summary) {
    ProgressBar bar("convert", run.step_count() - first_step, o.progress);
    ContentPool pool;
    ChunkSink sink(writer, run.step_count() - 1);
    std::size_t next_step = first_step;
    using T = std::shared_ptr<StepToken>;
    PipelineFailure failure;  // a throwing stage would cut short the others' nested loops
    auto read = [&](tbb::flow_control& fc) -> T {
        if (next_step >= run.step_count() || failure.failed()) {
            fc.stop();
            return nullptr;
        }
        auto t = std::make_shared<StepToken>();
        t->step = next_step++;
        t->content = pool.take();
        // The first step of an appended run stores its topology again: the previous one is
        // not re-read.
        failure.run([&] { reader.next_into(t->step, *t->content, t->topology_here); });
        if (failure.failed()) {
            fc.stop();
            return nullptr;
        }
        return t;
    };
    auto build = [&](T t) {
        if (!t || failure.failed()) {
            return t;
        }
        failure.run([&] { sink.add(*t); });
        summary.particles_written += t->content->particles.count();
        pool.give(std::move(t->content));
        return t;
    };
    auto commit = [&](const T& t) {
        if (!t || failure.failed()) {
            return;
        }
        failure.run([&] {
            ++summary.steps_written;
            if (t->built) {
                ++summary.chunks_written;
                writer.commit(std::move(*t->built));
            }
            bar.advance(1);
        });
    };
    tbb::parallel_pipeline(
        std::max<std::size_t>(2, o.steps_in_flight),
        tbb::make_filter<void, T>(tbb::filter_mode::serial_in_order, read) &
            tbb::make_filter<T, T>(tbb::filter_mode::serial_in_order, build) &
            tbb::make_filter<T, void>(tbb::filter_mode::serial_in_order, commit));
    failure.rethrow();
    bar.finish();
}

// Appended runs add to what the store's earlier conversions counted.
void record_tracking(store::StoreWriter& writer, const IdResolver& ids, bool append) {
    const auto& t = ids.tracking();
    const auto& before = writer.manifest().ids;
    writer.set_tracking_stats(
        t.linked + (append ? before.linked : 0), t.ambiguous + (append ? before.ambiguous : 0),
        t.born + (append ? before.born : 0), t.ended + (append ? before.ended : 0),
        t.expected_wrong + (append ? before.expected_wrong : 0.0));
}

// Positions are predicted with the velocity where the run has one: x + Δt·(v₀ + v₁)/2 misses
// by far less than the previous position alone (docs/store-format.md §Predicted blocks).
void predict_positions(store::StoreWriter& writer) {
    const auto& attributes = writer.manifest().attributes;
    for (std::size_t a = 1; a < attributes.size(); ++a) {
        if (attributes[a].components == 3 &&
            attribute_role(attributes[a].name) == AttributeRole::velocity) {
            writer.predict_positions_from(attributes[a].name);
            return;
        }
    }
}

store::StoreWriter open_writer(const std::filesystem::path& case_file,
                               const std::filesystem::path& store_path, const EnsightRun& run,
                               const Plan& plan, const ConvertOptions& o) {
    if (!o.append) {
        store::StoreWriter writer(store_path, new_header(case_file, run, plan), o.store, o.replace,
                                  o.when_locked);
        predict_positions(writer);
        return writer;
    }
    auto writer = store::StoreWriter::append(store_path, o.when_locked);
    check_same_columns(writer.manifest(), plan, o.store.position_precision);
    check_same_times(writer.manifest(), run, writer.next_step());
    predict_positions(writer);
    return writer;
}

}  // namespace

ConvertSummary convert_ensight(const std::filesystem::path& case_file,
                               const std::filesystem::path& store_path,
                               const ConvertOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    const auto run = EnsightRun::open(case_file);
    const auto plan = plan_of(run, case_file, options);
    auto writer = open_writer(case_file, store_path, run, plan, options);
    const std::size_t first_step = options.append ? writer.next_step() : 0;
    IdResolver ids(plan.ids, options.tracker);
    StepReader reader(run, plan.layout, plan.particles, ids);
    if (options.append && first_step > 0 && plan.ids.source == IdSource::track) {
        reader.resume_tracking(store::Store::open(store_path));
    }
    if (options.append && first_step > 0 && plan.ids.source == IdSource::order) {
        ids.expect_count(writer.manifest().steps.back().particles);
    }
    ConvertSummary summary;
    summary.steps_total = run.step_count();
    write_steps(run, reader, writer, first_step, options, summary);
    if (plan.ids.source == IdSource::track) {
        record_tracking(writer, ids, options.append);
    }
    writer.finish();
    const auto m = store::read_manifest(store_path);
    summary.stored_bytes = m.stored_bytes();
    summary.raw_bytes = m.raw_bytes();
    summary.ids = m.ids;
    summary.id_variable_by_name = plan.ids.by_name;
    summary.particle_part = plan.particles;
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

}  // namespace granary::convert
