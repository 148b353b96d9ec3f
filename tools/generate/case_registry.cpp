// The table of sample cases: name, one-line help and factory, in one place so that the CLI's
// help and the factory cannot drift apart.
#include <fmt/format.h>

#include <array>

#include "core/error.h"
#include "tools/generate/conveyor.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/ribbon_blender.h"
#include "tools/generate/rigid_rotation.h"
#include "tools/generate/rotating_drum.h"
#include "tools/generate/simple_shear.h"
#include "tools/generate/spouted_bed.h"

namespace granary::generate {
namespace {

struct CaseEntry {
    std::string_view name;
    std::unique_ptr<DemCase> (*make)(const CaseParameters&);
};

template <typename T>
std::unique_ptr<DemCase> make(const CaseParameters& p) {
    return std::make_unique<T>(p);
}

constexpr std::array<CaseEntry, 6> kCases{{
    {"ribbon-blender", &make<RibbonBlender>},
    {"conveyor", &make<Conveyor>},
    {"spouted-bed", &make<SpoutedBed>},
    {"rotating-drum", &make<RotatingDrum>},
    {"rigid-rotation", &make<RigidRotation>},
    {"simple-shear", &make<SimpleShear>},
}};

}  // namespace

std::vector<std::string_view> case_names() {
    std::vector<std::string_view> names;
    names.reserve(kCases.size());
    for (const auto& c : kCases) {
        names.push_back(c.name);
    }
    return names;
}

std::unique_ptr<DemCase> make_case(std::string_view name, const CaseParameters& parameters) {
    for (const auto& c : kCases) {
        if (c.name == name) {
            return c.make(parameters);
        }
    }
    throw ValueError(
        fmt::format("unknown case '{}'; the cases are: {}", name, fmt::join(case_names(), ", ")));
}

}  // namespace granary::generate
