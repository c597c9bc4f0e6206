// The public API (include/meshoffset/meshoffset.h) over the pipeline and core/operations.

#include "meshoffset/meshoffset.h"

#include <memory>

#include <nlohmann/json.hpp>

#include "error.h"
#include "check/evaluate.h"
#include "io/load_mesh.h"
#include "operations.h"
#include "parallel.h"
#include "pipeline.h"
#include "progress.h"
#include "input/validate_mesh.h"
#include "io/write_mesh.h"

namespace meshoffset {
namespace {

Mesh to_core(const TriangleMesh& m)
{
    Mesh out;
    out.positions.reserve(m.vertices.size());
    for (const auto& v : m.vertices) out.positions.emplace_back(v[0], v[1], v[2]);
    out.triangles = m.triangles;
    for (size_t t = 0; t < out.triangles.size(); ++t)
        for (const uint32_t v : out.triangles[t])
            if (v >= out.positions.size())
                throw InputError(ExitCode::input_corrupt, "triangle " + std::to_string(t) + " refers to vertex " +
                                                              std::to_string(v) + ", the mesh has " +
                                                              std::to_string(out.positions.size()) + " vertices");
    if (out.triangles.empty()) throw InputError(ExitCode::input_corrupt, "the mesh has no triangles");
    return out;
}

TriangleMesh to_public(const Mesh& m)
{
    TriangleMesh out;
    out.vertices.reserve(m.positions.size());
    for (const auto& p : m.positions) out.vertices.push_back({p.x, p.y, p.z});
    out.triangles = m.triangles;
    return out;
}

class CallbackProgress : public Progress {
public:
    explicit CallbackProgress(const ProgressCallback& f) : f_(f) {}
    void stage(const std::string& name) override { f_(name); }
    void done(const std::string&) override {}

private:
    const ProgressCallback& f_;
};

//! What every call does first: the thread limit, and the input as the pipeline takes it.
struct Prepared {
    std::unique_ptr<ThreadLimit> threads;
    Mesh mesh;
    MeshReport report;
    std::vector<std::string> warnings;
    OffsetOptions options;
};

enum class Read { solid, sheet };

//! Distance and tolerance of \p o in world units.
void resolve(const Settings& s, double diagonal, bool allow_negative, OffsetOptions& o)
{
    o.distance = resolve_length(s.distance, s.relative, diagonal, s.force, "distance", allow_negative);
    o.tolerance = s.tolerance == 0 ? kDefaultToleranceOfDiagonal * diagonal
                                   : resolve_length(s.tolerance, s.relative, diagonal, false, "tolerance");
}

Prepared prepare(const TriangleMesh& input, const Settings& s, Read how)
{
    Prepared p;
    p.threads = std::make_unique<ThreadLimit>(s.threads, "threads");
    LoadResult in = prepare_mesh(to_core(input), "the mesh");
    p.mesh = std::move(in.mesh), p.report = in.report;
    if (in.flipped) p.warnings.push_back("input was inverted (negative volume); flipped it outward");
    if (how == Read::sheet)
        read_as_sheet(p.mesh, p.report);
    else
        read_as_solid(p.mesh, p.report, s.strict, p.warnings);
    resolve(s, p.report.box.diagonal(), how == Read::solid, p.options);
    p.options.seed = s.seed;
    p.options.check = s.check;
    return p;
}

Stats to_public(const OffsetStats& st)
{
    Stats out;
    out.distance = st.distance, out.tolerance = st.tolerance;
    out.triangles = st.triangles, out.components = st.components;
    out.checked = st.checked, out.check_passed = st.check_passed;
    out.deviation = st.check_deviation;
    out.deviation_at = {st.check_where[0], st.check_where[1], st.check_where[2]};
    out.crossing_pairs = st.crossing_pairs, out.repair_rounds = st.repair_rounds;
    out.seconds = st.seconds;
    out.json = st.json();
    return out;
}

//! The offset itself, judged: thrown unless it is within its promise (or keep_defective).
OffsetResult run(const Mesh& mesh, const OffsetOptions& o, const Settings& s, const std::string& option)
{
    std::unique_ptr<CallbackProgress> progress;
    if (s.progress) progress = std::make_unique<CallbackProgress>(s.progress);
    OffsetResult r = offset_mesh(mesh, o, {.progress = progress.get()});
    const std::string what = defect_of(r, o.distance, option);
    if (what.empty()) return r;
    if (r.mesh.num_triangles() == 0) throw InputError(ExitCode::bad_distance, what);
    if (!s.keep_defective) throw InputError(ExitCode::defective_result, what);
    return r;
}

Result finish(OffsetResult&& r, std::vector<std::string>&& warnings)
{
    return {to_public(r.mesh), to_public(r.stats), std::move(warnings)};
}

} // namespace

Result offset(const TriangleMesh& input, const Settings& settings)
{
    Prepared p = prepare(input, settings, Read::solid);
    require_something_left(p.report.box, p.options.distance);
    return finish(run(p.mesh, p.options, settings, "distance"), std::move(p.warnings));
}

Result thicken(const TriangleMesh& sheet, const Settings& settings)
{
    if (settings.distance < 0) throw InputError(ExitCode::bad_distance, "thicken takes a positive distance");
    Prepared p = prepare(sheet, settings, Read::sheet);
    return finish(run(p.mesh, p.options, settings, "distance"), std::move(p.warnings));
}

Result hollow(const TriangleMesh& input, double wall, const Settings& settings)
{
    if (!(wall > 0)) throw InputError(ExitCode::bad_distance, "wall must be > 0");
    Settings inner = settings;
    inner.distance = -wall;
    Prepared p = prepare(input, inner, Read::solid);
    require_something_left(p.report.box, p.options.distance);
    Mesh outer = p.mesh;
    if (settings.distance != 0) {
        OffsetOptions o = p.options;
        o.distance = resolve_length(settings.distance, settings.relative, p.report.box.diagonal(), settings.force, "distance", true);
        outer = run(outer, o, settings, "distance").mesh;
    }
    OffsetResult cavity = run(outer, p.options, settings, "wall");
    cavity.mesh = hollow_shell(outer, cavity.mesh);
    return finish(std::move(cavity), std::move(p.warnings));
}

Evaluation evaluate(const TriangleMesh& input, const TriangleMesh& output, const Settings& settings)
{
    const ThreadLimit threads(settings.threads, "threads");
    LoadResult in = prepare_mesh(to_core(input), "the input");
    read_as_evaluated(in.mesh, in.report, settings.strict);
    OffsetOptions o;
    resolve(settings, in.report.box.diagonal(), true, o);
    Mesh out = to_core(output);
    weld_exact(out);
    const EvalResult e = evaluate_offset(in.mesh, out, {.distance = o.distance, .tolerance = o.tolerance});
    Evaluation r;
    r.hausdorff = e.hausdorff(), r.out_to_true = e.out_to_true, r.true_to_out = e.true_to_out;
    r.crease_error = e.crease_error, r.mean_abs_error = e.mean_abs_error;
    r.self_intersections = e.self_intersections, r.boundary_edges = e.boundary_edges;
    r.nonmanifold_edges = e.nonmanifold_edges, r.components = e.components, r.volume = e.volume;
    r.json = e.json();
    return r;
}

MeshInfo info(const TriangleMesh& mesh)
{
    const LoadResult in = prepare_mesh(to_core(mesh), "the mesh");
    const MeshReport& r = in.report;
    const Reading how = how_read(in.mesh, r);
    MeshInfo out;
    out.vertices = r.vertices, out.faces = r.faces, out.boundary_edges = r.boundary_edges;
    out.nonmanifold_edges = r.nonmanifold_edges, out.nonmanifold_vertices = r.nonmanifold_vertices;
    out.degenerate_faces = r.degenerate_faces, out.components = r.components, out.genus = r.genus;
    out.area = r.area, out.volume = r.signed_volume, out.diagonal = r.box.diagonal();
    out.closed_manifold = r.closed() && r.manifold() && r.oriented();
    out.read_as = how.verdict, out.repairs = how.repairs;
    auto j = nlohmann::ordered_json::parse(report_json(r));
    j.update(nlohmann::ordered_json{{"read_as", how.verdict}, {"ambiguous_area", how.ambiguous_area}, {"repairs", how.repairs}});
    out.json = j.dump();
    return out;
}

TriangleMesh load(const std::string& path) { return to_public(load_mesh(path).mesh); }

void save(const TriangleMesh& mesh, const std::string& path)
{
    check_output_path(path, "");
    write_mesh(to_core(mesh), path);
}

const char* version() { return MESHOFFSET_VERSION; }

} // namespace meshoffset
