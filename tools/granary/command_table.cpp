#include "tools/granary/command_table.h"

#include "core/edit_distance.h"

#include <algorithm>
#include <string>

namespace granary::cli {

const std::vector<Command>& commands() {
    static const std::vector<Command> table{
        {"generate",
         "Write a sample DEM run (ribbon-blender, conveyor, spouted-bed, rotating-drum, "
         "rigid-rotation, simple-shear) as EnSight",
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
        {"grid", "Coarse-grain store steps into continuum fields on OpenVDB grids (.vdb)",
         &setup_grid},
        {"compare", "Compare two rendered framebuffers (.exr): ids, depth, colour", &setup_compare},
        {"streamlines", "Write streamlines of a velocity grid (.vdb) as .vtp", &setup_streamlines},
        {"isosurface", "Write the iso-surface of a grid (.vdb) as a triangle mesh (.vtp, .obj)",
         &setup_isosurface},
        {"demo", "Generate the demo data set and print its summary", &setup_demo},
    };
    return table;
}

std::string_view closest_command(std::string_view word) {
    std::vector<std::string_view> names;
    for (const auto& c : commands()) {
        names.push_back(c.name);
    }
    return closest_name(word, names);
}

}  // namespace granary::cli
