#include "tools/granary/command_table.h"

#include <algorithm>
#include <numeric>
#include <string>

namespace granary::cli {

const std::vector<Command>& commands() {
    static const std::vector<Command> table{
        {"generate", "Write a sample DEM run (ribbon-blender, conveyor, spouted-bed) as EnSight",
         &setup_generate},
        {"convert", "Convert an EnSight run into a Granary store (--append for new steps)",
         &setup_convert},
        {"info", "Print what an EnSight run or a Granary store holds", &setup_info},
        {"verify", "Check every block of a Granary store against its checksum", &setup_verify},
        {"pathlines", "Write particle paths from a store as .vtp (ParaView) or .csv",
         &setup_pathlines},
        {"export", "Write store steps as VTK files for ParaView (.vtp, .pvd)", &setup_export},
        {"render", "Render steps of a store to EXR or PNG (Embree reference ray tracer)",
         &setup_render},
        {"compare", "Compare two rendered framebuffers (.exr): ids, depth, colour", &setup_compare},
        {"demo", "Generate the demo data set and print its summary", &setup_demo},
    };
    return table;
}

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    std::iota(row.begin(), row.end(), std::size_t{0});
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = up;
        }
    }
    return row[b.size()];
}
}  // namespace

std::string_view closest_command(std::string_view word) {
    std::string_view best;
    std::size_t best_distance = 3;  // more than two edits away is not a typo
    for (const auto& c : commands()) {
        const auto d = edit_distance(word, c.name);
        if (d < best_distance) {
            best = c.name;
            best_distance = d;
        }
    }
    return best;
}

}  // namespace granary::cli
