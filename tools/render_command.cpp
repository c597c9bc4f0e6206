#include "render_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "error.h"
#include "image_io.h"
#include "index/triangle_tree.h"
#include "mesh_image.h"
#include "io/write_mesh.h"

namespace meshoffset::cli {
namespace {

// Blue (no error) through green and yellow to red (error_scale and above).
glm::vec3 colormap(double x)
{
    x = std::clamp(x, 0.0, 1.0);
    const glm::vec3 stops[4] = {{0.15f, 0.3f, 0.85f}, {0.2f, 0.75f, 0.35f}, {0.95f, 0.85f, 0.2f}, {0.9f, 0.15f, 0.1f}};
    const double s = x * 3;
    const int i = std::min(2, int(s));
    const float f = float(s - i);
    return stops[i] * (1 - f) + stops[i + 1] * f;
}

std::string short_number(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2e", v);
    return buf;
}

} // namespace

void check_render_args(const std::string& view, const std::string& size)
{
    static const char* const views[] = {"iso", "x", "y", "z", "-x", "-y", "-z"};
    if (std::find(std::begin(views), std::end(views), view) == std::end(views))
        throw InputError(ExitCode::usage, "--view must be one of iso, x, y, z, -x, -y, -z; got '" + view + "'");
    unsigned w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(size.c_str(), "%ux%u%c", &w, &h, &tail) != 2 || w == 0 || h == 0 || w > 8192 || h > 8192)
        throw InputError(ExitCode::usage, "--size must be WIDTHxHEIGHT (at most 8192x8192), got '" + size + "'");
}

void render_png(const Mesh& mesh, const std::string& path, const RenderArgs& a)
{
    check_render_args(a.view, a.size);
    unsigned w = 0, h = 0;
    std::sscanf(a.size.c_str(), "%ux%u", &w, &h);
    render::ImageOptions o;
    o.width = w, o.height = h, o.view = a.view, o.overlay = a.overlay;
    std::vector<glm::vec3> colors;
    double scale = 0;
    if (a.reference) {
        // Error at each face centre: the vertices of a good offset lie on it, the chords do not.
        const TriangleTree grid(*a.reference);
        std::vector<double> err(mesh.triangles.size());
        for (size_t f = 0; f < mesh.triangles.size(); ++f) {
            const auto& t = mesh.triangles[f];
            const glm::dvec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
            const double d2 = grid.distance2_within(c, 2 * a.distance);
            err[f] = std::isfinite(d2) ? std::abs(std::sqrt(d2) - a.distance) : a.distance;
        }
        scale = a.error_scale > 0 ? a.error_scale : std::max(1e-300, *std::max_element(err.begin(), err.end()));
        colors.resize(err.size());
        for (size_t f = 0; f < err.size(); ++f) colors[f] = colormap(err[f] / scale);
        o.face_colors = &colors;
    }
    render::ImageOutcome img = render::render_mesh_image(mesh, o);
    if (!img.ok) throw InputError(ExitCode::internal, "render failed: " + img.error);
    if (a.reference) {
        // Legend: a colour bar along the bottom right with its two end values.
        const int bw = int(w) / 3, bh = std::max(8, int(h) / 40), x0 = int(w) - bw - 20, y0 = int(h) - bh - 30;
        for (int y = y0; y < y0 + bh; ++y)
            for (int x = x0; x < x0 + bw; ++x) {
                const glm::vec3 c = colormap(double(x - x0) / (bw - 1));
                uint8_t* p = &img.rgba[(size_t(y) * w + x) * 4];
                p[0] = uint8_t(c.r * 255), p[1] = uint8_t(c.g * 255), p[2] = uint8_t(c.b * 255), p[3] = 255;
            }
        const int s = std::max(1, int(h) / 400);
        draw_text(img.rgba, w, h, x0, y0 + bh + 4, "0", s, 40, 40, 40);
        const std::string hi = short_number(scale);
        draw_text(img.rgba, w, h, x0 + bw - int(hi.size()) * 6 * s, y0 + bh + 4, hi, s, 40, 40, 40);
    }
    const auto png = encode_png(img.rgba, img.width, img.height);
    write_bytes_atomic(path, png.data(), png.size());
}

} // namespace meshoffset::cli
