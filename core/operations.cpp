#include "operations.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "error.h"
#include "geom/intersect.h"
#include "geom/winding.h"
#include "input/solid.h"
#include "types/topology.h"
#include "input/repair_input.h"
#include "input/two_sided.h"

namespace meshoffset {

double resolve_length(double value, bool relative, double diagonal, bool force, const std::string& name, bool allow_negative)
{
    const double d = relative ? value * diagonal : value;
    std::ostringstream v;
    v << d;
    if (!std::isfinite(d)) throw InputError(ExitCode::bad_distance, name + " is not finite");
    if (d == 0 || (d < 0 && !allow_negative))
        throw InputError(ExitCode::bad_distance, name + (allow_negative ? " must not be 0" : " must be > 0, got " + v.str()));
    if (std::abs(d) > kMaxRelativeDistance * diagonal && !force) {
        std::ostringstream dg;
        dg << diagonal;
        throw InputError(ExitCode::bad_distance, name + " " + v.str() + " is more than 10x the bbox diagonal " + dg.str() +
                                                     "; pass --force if that is intended");
    }
    return d;
}

void read_as_solid(Mesh& mesh, MeshReport& report, bool strict, std::vector<std::string>& warnings)
{
    const bool clean = report.closed() && report.manifold() && report.oriented() && report.degenerate_faces == 0;
    if (strict || report.nonfinite_vertices || report.faces == 0 || clean) {
        require_closed_manifold(report);
        return;
    }
    RepairResult rr = repair_input(mesh);
    require_inside(rr);
    for (const std::string& w : rr.warnings()) warnings.push_back(w);
    mesh = std::move(rr.mesh);
    report = validate_mesh(mesh);
}

namespace {

// Beyond this many components, info does not ask which lie inside the others (one exact
// winding number over the rest of the mesh each).
constexpr size_t kMaxShellsToNest = 256;

} // namespace

Reading how_read(const Mesh& mesh, const MeshReport& r)
{
    Reading out;
    const bool clean = r.closed() && r.manifold() && r.oriented() && r.degenerate_faces == 0;
    if (clean) out.verdict = "a clean closed 2-manifold";
    if (!clean && r.nonfinite_vertices == 0 && r.faces > 0) {
        const RepairResult rr = repair_input(mesh);
        out.repairs = rr.warnings();
        out.ambiguous_area = rr.ambiguous_area;
        out.verdict = rr.ambiguous_area > kMaxAmbiguousArea ? "no solid (an open sheet: meshoffset thicken)"
                                                            : "the winding number's solid, after the repairs below";
    }
    if (r.nonfinite_vertices || r.faces == 0) return out;
    // How the shells meet: crossings and faces lying on faces are read by the winding number
    // point by point (solid.h), whatever the topology says.
    const auto meeting = meeting_pairs(mesh);
    for (const auto& [i, j] : meeting) out.crossing_pairs += faces_cross(mesh.positions, mesh.triangles[i], mesh.triangles[j]);
    out.stacked_pairs = meeting.size() - out.crossing_pairs;
    size_t count = 0;
    const std::vector<uint32_t> component = face_components(mesh, count);
    if (count > 1 && count <= kMaxShellsToNest) {
        // Nested: meets no other shell, and the others' winding number at it is at least 1/2.
        std::vector<uint8_t> meets(count, 0);
        for (const auto& [i, j] : meeting)
            if (component[i] != component[j]) meets[component[i]] = meets[component[j]] = 1;
        std::vector<uint32_t> probe(count, kNone);
        for (size_t f = 0; f < mesh.triangles.size(); ++f)
            if (probe[component[f]] == kNone) probe[component[f]] = mesh.triangles[f][0];
        for (uint32_t c = 0; c < count; ++c) {
            if (meets[c]) continue;
            Mesh rest;
            rest.positions = mesh.positions;
            for (size_t f = 0; f < mesh.triangles.size(); ++f)
                if (component[f] != c) rest.triangles.push_back(mesh.triangles[f]);
            out.shells_inside += std::abs(winding_number(rest, mesh.positions[probe[c]])) >= 0.5;
        }
    }
    if (clean && (out.crossing_pairs || out.stacked_pairs || out.shells_inside))
        out.verdict = "a closed 2-manifold whose shells cross, touch or nest: the winding number's solid, their union";
    return out;
}

void read_as_sheet(Mesh& mesh, MeshReport& report)
{
    require_sheet(report);
    mesh = make_two_sided(mesh);
    report = validate_mesh(mesh);
}

void read_as_evaluated(Mesh& mesh, MeshReport& report, bool strict)
{
    std::vector<std::string> ignored;
    if (!report.boundary_edges || !report.manifold() || report.nonfinite_vertices) {
        read_as_solid(mesh, report, strict, ignored);
        return;
    }
    if (strict) {
        read_as_sheet(mesh, report);
        return;
    }
    // One repair decides both whether it is a sheet and, if not, the solid (as read_as_solid
    // would make it from the same repair: its inside is not ambiguous).
    RepairResult rr = repair_input(mesh);
    if (rr.ambiguous_area > kMaxAmbiguousArea) {
        read_as_sheet(mesh, report);
        return;
    }
    mesh = std::move(rr.mesh);
    report = validate_mesh(mesh);
}

void require_something_left(const Box& box, double distance)
{
    const glm::dvec3 size = box.hi - box.lo;
    const double thinnest = std::min({size.x, size.y, size.z});
    if (distance < 0 && -2 * distance >= thinnest) {
        std::ostringstream s;
        s << "nothing is left: the part is nowhere thicker than its smallest box side " << thinnest << " <= 2 x " << -distance;
        throw InputError(ExitCode::bad_distance, s.str());
    }
}

std::string defect_of(const OffsetResult& r, double distance, const std::string& option)
{
    if (r.mesh.num_triangles() == 0) {
        std::ostringstream s;
        s << "nothing is left: the part is nowhere thicker than 2 x " << -distance << " (" << option << ")";
        return s.str();
    }
    if (r.ok()) return "";
    const OffsetStats& st = r.stats;
    if (!r.watertight())
        return "result is not watertight: " + std::to_string(st.boundary_edges) + " boundary edges, " +
               std::to_string(st.nonmanifold_edges) + " non-manifold edges, " + std::to_string(st.nonmanifold_vertices) +
               " non-manifold vertices";
    char line[320];
    std::snprintf(line, sizeof line,
                  "result misses its tolerance after %zu repair round%s: deviation %.3g = %.2f t at (%.6g, %.6g, %.6g), "
                  "%zu crossing triangle pairs",
                  st.repair_rounds, st.repair_rounds == 1 ? "" : "s", st.check_deviation, st.check_deviation / st.tolerance,
                  st.check_where[0], st.check_where[1], st.check_where[2], st.crossing_pairs);
    return line;
}

Mesh hollow_shell(const Mesh& outer, const Mesh& inner)
{
    Mesh shell = outer;
    const uint32_t base = uint32_t(shell.positions.size());
    shell.positions.insert(shell.positions.end(), inner.positions.begin(), inner.positions.end());
    for (auto t : reversed(inner).triangles) shell.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    return shell;
}

} // namespace meshoffset
