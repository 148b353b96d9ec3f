#include "bench/vtk_sphere_baseline.h"

#include <X11/Xlib.h>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkOpenGLSphereMapper.h>
#include <vtkPointData.h>
#include <vtkPointGaussianMapper.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_timing.h"
#include "scene/colormap.h"

namespace granary::bench {

namespace {

// The sphere splat: vtkPointGaussianMapper hands the fragment shader offsetVCVSOutput, the
// fragment's offset from the splat centre in units of the splat's scale (= our radius, as the
// scale array holds radii and ScaleFactor is 1). Outside the unit disk is not the sphere; inside,
// the normal of the sphere point in front of the fragment follows from the offset, lit by a
// headlight with some ambient: the mapper compiles its shader with VTK's lighting off.
// The depth stays that of the camera-facing triangle through the centre: not corrected, as in
// ParaView's "Sphere" preset. "//VTK::Color::Impl" first keeps VTK's colour mapping before it.
constexpr const char* kSphereSplatShader =
    "//VTK::Color::Impl\n"
    "  float r2 = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);\n"
    "  if (r2 > 1.0) { discard; }\n"
    "  vec3 sphereNormal = vec3(offsetVCVSOutput.xy, sqrt(1.0 - r2));\n"
    "  float shade = 0.15 + 0.85 * sphereNormal.z;\n"
    "  diffuseColor *= shade;\n"
    "  ambientColor *= shade;\n";

// The splat triangle circumscribes a disk of TriangleScale x scale. VTK's default, 3, suits
// Gaussians (3 sigma); the sphere needs the unit disk only, so 1 (9 x fewer fragments).
constexpr float kSplatTriangleScale = 1.0f;

constexpr int kLookupTableSize = 256;

// The X connection VTK's windows use, opened on first use and kept for the life of the process:
// VTK's X window aborts the process when it cannot connect, so asking X first turns a missing
// display into an exception; and Xvfb (xvfb-run starts it without -noreset) resets when its last
// client leaves, refusing connections meanwhile, so a second window of our own would abort.
Display* x_display() {
    static Display* const display = XOpenDisplay(nullptr);
    if (display == nullptr) {
        const char* name = std::getenv("DISPLAY");
        throw std::runtime_error(std::string("VTK baseline: no X display (DISPLAY=") +
                                 (name != nullptr ? name : "unset") +
                                 "); Debian's VTK 9.1 renders through GLX only: run under "
                                 "xvfb-run -a -s \"-screen 0 1920x1080x24\"");
    }
    return display;
}

// The "OpenGL renderer string:" line of ReportCapabilities (GL_RENDERER).
std::string gl_renderer_of(vtkRenderWindow* window) {
    const char* report = window->ReportCapabilities();
    const std::string text = report != nullptr ? report : "";
    const std::string key = "OpenGL renderer string:";
    const std::size_t at = text.find(key);
    if (at == std::string::npos) {
        return "unknown";
    }
    std::size_t begin = at + key.size();
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    while (begin < end && text[begin] == ' ') {
        ++begin;
    }
    return text.substr(begin, end - begin);
}

// Particles as points with two point arrays: "scalar" (the active scalars, coloured through
// the lookup table) and "radius" (float: vtkOpenGLSphereMapper reads it as float*).
vtkSmartPointer<vtkPolyData> particle_polydata(const std::vector<glm::vec4>& spheres,
                                               const std::vector<float>& scalar) {
    const auto n = static_cast<vtkIdType>(spheres.size());
    vtkNew<vtkFloatArray> xyz;
    xyz->SetNumberOfComponents(3);
    xyz->SetNumberOfTuples(n);
    vtkNew<vtkFloatArray> radius;
    radius->SetName("radius");
    radius->SetNumberOfTuples(n);
    vtkNew<vtkFloatArray> value;
    value->SetName("scalar");
    value->SetNumberOfTuples(n);
    float* p = xyz->GetPointer(0);
    float* r = radius->GetPointer(0);
    float* v = value->GetPointer(0);
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        p[3 * i + 0] = spheres[i].x;
        p[3 * i + 1] = spheres[i].y;
        p[3 * i + 2] = spheres[i].z;
        r[i] = spheres[i].w;
        v[i] = scalar[i];
    }
    vtkNew<vtkPoints> points;
    points->SetData(xyz);
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->GetPointData()->SetScalars(value);
    poly->GetPointData()->AddArray(radius);
    return poly;
}

// One vertex cell per point: vtkOpenGLSphereMapper (9.1) draws nothing for points without cells
// (vtkPointGaussianMapper draws all points when there are none, and copies them when there are).
void add_vertex_cells(vtkPolyData* poly) {
    const vtkIdType n = poly->GetNumberOfPoints();
    vtkNew<vtkIdTypeArray> connectivity;
    connectivity->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i) {
        connectivity->SetValue(i, i);
    }
    vtkNew<vtkCellArray> verts;
    if (!verts->SetData(1, connectivity)) {
        throw std::runtime_error("VTK baseline: could not build the vertex cells");
    }
    poly->SetVerts(verts);
}

// Viridis from our own table (sRGB entries, as VTK's colours are display values).
vtkSmartPointer<vtkLookupTable> viridis_table(float lo, float hi) {
    const auto& map = render::ColorMap::named("viridis");
    auto lut = vtkSmartPointer<vtkLookupTable>::New();
    lut->SetNumberOfTableValues(kLookupTableSize);
    for (int i = 0; i < kLookupTableSize; ++i) {
        const glm::vec3 c = map.sample_srgb(static_cast<float>(i) / (kLookupTableSize - 1));
        lut->SetTableValue(i, c.r, c.g, c.b, 1.0);
    }
    // VTK needs a range of positive width; our lo == hi is a step, close enough for timing.
    const double top = hi > lo ? double{hi} : double{lo} + 1e-6;
    lut->SetTableRange(lo, top);
    return lut;
}

vtkSmartPointer<vtkPolyDataMapper> make_mapper(VtkSphereMapper kind, std::string& name) {
    if (kind == VtkSphereMapper::point_gaussian) {
        auto m = vtkSmartPointer<vtkPointGaussianMapper>::New();
        // The scale array is the splat's radius in world units: the triangle is sized
        // radius x ScaleFactor x TriangleScale and the shader's offsets are in units of
        // radius x ScaleFactor.
        m->SetScaleArray("radius");
        m->SetScaleFactor(1.0);
        m->EmissiveOff();  // opaque, depth-tested splats instead of additive blending
        m->SetSplatShaderCode(kSphereSplatShader);
        m->SetTriangleScale(kSplatTriangleScale);
        name = "vtkPointGaussianMapper (sphere splat shader, triangle scale 1)";
        return m;
    }
    auto m = vtkSmartPointer<vtkOpenGLSphereMapper>::New();
    m->SetScaleArray("radius");
    name = "vtkOpenGLSphereMapper";
    return m;
}

void set_camera(vtkCamera* vc, const render::Camera& c) {
    vc->SetPosition(c.eye.x, c.eye.y, c.eye.z);
    vc->SetFocalPoint(c.look_at.x, c.look_at.y, c.look_at.z);
    vc->SetViewUp(c.up.x, c.up.y, c.up.z);
    // VTK's view angle is the full vertical one (UseHorizontalViewAngle off), as ours.
    vc->UseHorizontalViewAngleOff();
    vc->SetViewAngle(c.fov_y_degrees);
    if (c.projection == render::Projection::orthographic) {
        vc->ParallelProjectionOn();
        vc->SetParallelScale(0.5 * double{c.ortho_height});  // half height, in world units
    } else {
        vc->ParallelProjectionOff();
    }
}

void read_image(vtkRenderWindow* window, int width, int height, VtkSphereImage& out) {
    vtkNew<vtkUnsignedCharArray> pixels;
    // Front buffer: what the last Render() finished (vtkWindowToImageFilter's default).
    window->GetPixelData(0, 0, width - 1, height - 1, 1, pixels, 0);
    const int components = pixels->GetNumberOfComponents();
    if (pixels->GetNumberOfTuples() != vtkIdType{width} * height || components < 3) {
        throw std::runtime_error("VTK baseline: could not read the rendered image back");
    }
    out.width = width;
    out.height = height;
    out.rgb.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
    const unsigned char* src = pixels->GetPointer(0);
    const auto w = static_cast<std::size_t>(width);
    for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y) {
        // VTK's row 0 is the bottom one.
        const std::size_t src_row = static_cast<std::size_t>(height) - 1 - y;
        for (std::size_t x = 0; x < w; ++x) {
            const unsigned char* s = src + (src_row * w + x) * static_cast<std::size_t>(components);
            std::uint8_t* d = out.rgb.data() + (y * w + x) * 3;
            d[0] = s[0];
            d[1] = s[1];
            d[2] = s[2];
        }
    }
}

}  // namespace

const char* to_string(VtkSphereMapper mapper) {
    return mapper == VtkSphereMapper::point_gaussian ? "point_gaussian" : "opengl_sphere";
}

VtkSphereTiming time_vtk_spheres(const std::vector<glm::vec4>& spheres,
                                 const std::vector<float>& scalar, float lo, float hi,
                                 const render::Camera& camera, int width, int height, int frames,
                                 VtkSphereMapper mapper, VtkSphereImage* last_frame) {
    if (spheres.size() != scalar.size()) {
        throw std::invalid_argument("VTK baseline: " + std::to_string(spheres.size()) +
                                    " spheres but " + std::to_string(scalar.size()) + " scalars");
    }
    if (width <= 0 || height <= 0 || frames <= 0) {
        throw std::invalid_argument("VTK baseline: width, height and frames must be positive");
    }
    Display* const display = x_display();

    VtkSphereTiming timing;
    const auto poly = particle_polydata(spheres, scalar);
    const auto lut = viridis_table(lo, hi);
    if (mapper == VtkSphereMapper::opengl_sphere) {
        add_vertex_cells(poly);
    }
    const auto spheres_mapper = make_mapper(mapper, timing.mapper);
    spheres_mapper->SetInputData(poly);
    spheres_mapper->SetLookupTable(lut);
    spheres_mapper->UseLookupTableScalarRangeOn();
    spheres_mapper->SetColorModeToMapScalars();
    spheres_mapper->SetScalarModeToUsePointData();
    spheres_mapper->ScalarVisibilityOn();

    vtkNew<vtkActor> actor;
    actor->SetMapper(spheres_mapper);

    vtkNew<vtkRenderer> renderer;
    renderer->SetBackground(1.0, 1.0, 1.0);
    renderer->AddActor(actor);
    vtkNew<vtkCamera> view;
    set_camera(view, camera);
    renderer->SetActiveCamera(view);
    // Near and far planes around the spheres themselves, not just their centres.
    double bounds[6] = {0, -1, 0, -1, 0, -1};
    if (!spheres.empty()) {
        bounds[0] = bounds[2] = bounds[4] = 1e300;
        bounds[1] = bounds[3] = bounds[5] = -1e300;
        for (const glm::vec4& s : spheres) {
            for (int a = 0; a < 3; ++a) {
                bounds[2 * a] = std::min(bounds[2 * a], double{s[a]} - double{s.w});
                bounds[2 * a + 1] = std::max(bounds[2 * a + 1], double{s[a]} + double{s.w});
            }
        }
        renderer->ResetCameraClippingRange(bounds);
    }

    vtkNew<vtkRenderWindow> window;
    window->SetDisplayId(display);  // not owned: VTK leaves it open
    window->SetOffScreenRendering(1);
    window->SetMultiSamples(0);  // VTK's default asks for 8x MSAA; ours draws one sample
    window->SetSize(width, height);
    window->AddRenderer(renderer);
    if (auto* gl = vtkOpenGLRenderWindow::SafeDownCast(window); gl != nullptr) {
        if (gl->SupportsOpenGL() == 0) {
            throw std::runtime_error("VTK baseline: no suitable OpenGL context: " +
                                     gl->GetOpenGLSupportMessage());
        }
    } else {
        throw std::runtime_error(
            "VTK baseline: vtkRenderWindow is not an OpenGL window (RenderingOpenGL2 not "
            "initialised?)");
    }

    const auto first = Clock::now();
    window->Render();
    window->WaitForCompletion();
    timing.first_frame_seconds = seconds_since(first);
    timing.gl_renderer = gl_renderer_of(window);
    const int* size = window->GetSize();
    if (size[0] != width || size[1] != height) {
        throw std::runtime_error("VTK baseline: asked for " + std::to_string(width) + "x" +
                                 std::to_string(height) + ", VTK rendered " +
                                 std::to_string(size[0]) + "x" + std::to_string(size[1]));
    }

    std::vector<double> seconds;
    seconds.reserve(static_cast<std::size_t>(frames));
    for (int f = 0; f < frames; ++f) {
        const auto start = Clock::now();
        window->Render();
        window->WaitForCompletion();
        seconds.push_back(seconds_since(start));
    }
    timing.seconds_per_frame = median(seconds);
    timing.frames = frames;

    if (last_frame != nullptr) {
        read_image(window, width, height, *last_frame);
    }
    return timing;
}

}  // namespace granary::bench
