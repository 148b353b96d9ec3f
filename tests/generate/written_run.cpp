#include "tests/generate/written_run.h"

#include <gtest/gtest.h>

#include <string>

#include "formats/ensight/ensight_run.h"
#include "tools/generate/run_writer.h"

namespace granary::generate::testing {
namespace {

std::vector<glm::dvec3> triples(const std::vector<float>& v) {
    std::vector<glm::dvec3> out(v.size() / 3);
    for (std::size_t i = 0; i < out.size(); ++i) {
        out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    }
    return out;
}

const std::vector<float>& values(const ensight::StepData& data, const std::string& name) {
    const ensight::VariableData* v = data.find_variable(name);
    if (v == nullptr) {
        ADD_FAILURE() << "the run has no variable " << name;
        static const std::vector<float> kNone;
        return kNone;
    }
    return v->particle_values;
}

}  // namespace

std::vector<WrittenStep> write_and_read(const DemCase& c, const std::filesystem::path& dir,
                                        int steps, const ensight::WriteOptions& write) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    RunOptions o;
    o.write = write;
    o.steps = steps;
    o.shuffle = true;
    o.progress = false;
    const RunSummary summary = write_run(c, dir, o);
    const auto run = ensight::EnsightRun::open(dir / summary.case_file);
    std::vector<WrittenStep> out;
    for (std::size_t step = 0; step < run.step_count(); ++step) {
        const ensight::StepData data = run.load(step);
        WrittenStep s;
        s.time = data.time;
        s.id = data.particles->ids;
        s.position = triples(data.particles->xyz);
        s.velocity = triples(values(data, "velocity"));
        s.angular_velocity = triples(values(data, "angular_velocity"));
        const auto& radius = values(data, "radius");
        const auto& material = values(data, "material");
        s.radius.assign(radius.begin(), radius.end());
        s.material.assign(material.begin(), material.end());
        out.push_back(std::move(s));
    }
    return out;
}

}  // namespace granary::generate::testing
