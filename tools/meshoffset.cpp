// meshoffset: positive offsets of closed triangle meshes (interior ball pivoting).
// The only place that catches errors, prints one line and picks the exit code.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <unistd.h>


#include "cli_options.h"
#include "operations.h"
#include "parallel.h"
#include "pipeline.h"
#include "input/repair_input.h"
#include "index/triangle_tree.h"
#include "render_command.h"
#include "batch.h"
#include "input/two_sided.h"
#include "surfel_prefilter.h"
#include "cloud/trim_exact.h"
#include "error.h"
#include "check/evaluate.h"
#include "io/load_mesh.h"
#include "shapes.h"
#include "input/validate_mesh.h"
#include "vk_context.h"
#include "io/write_cloud.h"
#include "io/write_mesh.h"

using namespace meshoffset;

namespace {

struct Args {
    std::string input, output, distance, tolerance, stats;
    double resolution = 0;
    int threads = 0;
    uint64_t seed = 1;
    bool json = false, force = false, no_prefilter = false, quiet = false, keep_defective = false, no_check = false;
    std::string shape;
    std::string backend = "auto", prefilter = "auto";
    int views = 6;
    std::string render, view = "iso", size = "1024x768", overlay, reference;
    bool error_map = false;
    std::string wall; // hollow
    bool strict = false;
};

void print_warning(const std::string& msg) { std::fprintf(stderr, "meshoffset: warning: %s\n", msg.c_str()); }

//! One line per stage on stderr, only on a terminal (a batch log wants the JSON, not this).
class TerminalProgress : public Progress {
public:
    void stage(const std::string& name) override
    {
        t0_ = std::chrono::steady_clock::now();
        std::fprintf(stderr, "  %-26s", (name + " ...").c_str());
        std::fflush(stderr);
    }
    void done(const std::string& summary) override
    {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
        std::fprintf(stderr, " %7.2f s  %s\n", s, summary.c_str());
    }

private:
    std::chrono::steady_clock::time_point t0_;
};

struct Prepared {
    LoadResult in;
    OffsetOptions options;
};

//! Runs \p f, naming \p path in what it throws about the input (no solid, every face
//! degenerate), as the reader's messages do: in a batch the line is all the user sees.
template <class F> void naming_input(const std::string& path, F&& f)
{
    try {
        f();
    } catch (const InputError& e) {
        const std::string message = e.what();
        if (message.find(path) != std::string::npos) throw;
        throw InputError(e.code(), path + ": " + message);
    }
}

//! The input as the solid it bounds (operations.h), one warning line per kind of repair.
void read_solid(LoadResult& in, const Args& a, bool warn = true)
{
    std::vector<std::string> warnings;
    naming_input(a.input, [&] { read_as_solid(in.mesh, in.report, a.strict, warnings); });
    if (warn)
        for (const std::string& w : warnings) print_warning(w);
}

//! --distance and --tolerance as given: parsed before the mesh is loaded, so that a malformed
//! number is reported first; resolved against the diagonal afterwards.
struct Targets {
    cli::DistanceArg distance, tolerance;
};


Targets parse_targets(const Args& a)
{
    return {cli::parse_distance(a.distance, "--distance"),
            a.tolerance.empty() ? cli::DistanceArg{kDefaultToleranceOfDiagonal, true}
                                : cli::parse_distance(a.tolerance, "--tolerance")};
}

//! Fills distance and tolerance of \p o in world units.
void resolve_targets(const Targets& t, const Args& a, double diagonal, OffsetOptions& o)
{
    o.distance = cli::resolve_distance(t.distance, diagonal, a.force, "--distance", true);
    o.tolerance = cli::resolve_distance(t.tolerance, diagonal, false, "--tolerance");
}

//! Everything an offset-like command checks before it starts work.
//! \param sheet the input is an open sheet to thicken: it is checked as one and replaced by
//! its two-sided closed surface (two_sided.h)
Prepared prepare_offset(const Args& a, const std::string& out_ext, bool sheet = false)
{
    const Targets targets = parse_targets(a);
    Prepared p{load_mesh(a.input), {}};
    if (sheet) {
        if (targets.distance.value < 0) throw InputError(ExitCode::bad_distance, "thicken takes a positive --distance");
        naming_input(a.input, [&] { read_as_sheet(p.in.mesh, p.in.report); });
    } else {
        read_solid(p.in, a);
    }
    if (p.in.flipped) print_warning("input was inverted (negative volume); flipped it outward");
    resolve_targets(targets, a, p.in.report.box.diagonal(), p.options);
    if (a.resolution < 0 || !std::isfinite(a.resolution))
        throw InputError(ExitCode::bad_distance, "--resolution must be a positive number");
    p.options.resolution = a.resolution;
    p.options.seed = a.seed;
    p.options.check = !a.no_check;
    require_something_left(p.in.report.box, p.options.distance);
    check_output_path(a.output, a.input, out_ext);
    if (!a.render.empty()) {
        check_output_path(a.render, a.input, "png");
        cli::check_render_args(a.view, a.size);
    }
    if (!a.stats.empty()) {
        check_output_path(a.stats, a.input, "json");
        if (std::filesystem::weakly_canonical(a.stats) == std::filesystem::weakly_canonical(a.output))
            throw InputError(ExitCode::output_path, "--stats and the output are the same file");
    }
    return p;
}

//! Progress lines on a terminal unless --quiet, and the prefilter --prefilter asks for. auto
//! runs it only on a real GPU with doubles in shaders: on lavapipe and the CPU splatter it costs more than exact
//! trimming saves (bench/results/prefilter.md), so there exact trimming alone is the faster way
//! to the same output.
Hooks terminal_hooks(const Args& a, TerminalProgress& progress)
{
    Hooks hooks;
    hooks.progress = !a.quiet && isatty(2) ? &progress : nullptr;
    if (a.no_prefilter) return hooks;
    if (a.prefilter != "auto" && a.prefilter != "vulkan" && a.prefilter != "cpu")
        throw InputError(ExitCode::usage, "--prefilter must be auto, vulkan or cpu");
    if (a.prefilter == "auto") {
        // The probe runs beside the first stages; the pipeline asks for its answer when the
        // sheets are about to be made. Without a GPU device node there is nothing to ask.
        auto probe = render::may_have_gpu() ? std::make_shared<render::ProbeApart>() : nullptr;
        auto chosen = std::make_shared<std::optional<Prefilter>>();
        const bool note = hooks.progress != nullptr;
        hooks.prefilter_later = [probe, chosen, note]() {
            if (!chosen->has_value()) {
                const render::ProbeOutcome p = probe ? probe->answer() : render::ProbeOutcome{.error = "no GPU device in /dev"};
                if (!p.ok || !p.device.is_gpu || !p.device.float64) {
                    const std::string why = !probe             ? p.error
                                            : !p.ok            ? "no Vulkan device: " + p.error
                                            : !p.device.is_gpu ? "no GPU; " + p.device.name + " is slower than exact trimming"
                                                               : p.device.name + " has no 64-bit floats in shaders";
                    if (note) // a note for the terminal, like the progress lines (the stats say it too)
                        std::fprintf(stderr, "meshoffset: prefilter off, exact trimming only (%s)\n", why.c_str());
                    *chosen = Prefilter{};
                } else {
                    *chosen = render::make_surfel_prefilter({.backend = "vulkan"});
                }
            }
            return **chosen;
        };
        return hooks;
    }
    hooks.prefilter = render::make_surfel_prefilter({.backend = a.prefilter});
    return hooks;
}

int run_info(const Args& a)
{
    LoadResult in = load_mesh(a.input);
    // How offset will read it: the repairs it makes and whether a solid is left.
    const Reading how = how_read(in.mesh, in.report);
    const std::vector<std::string>& reading = how.repairs;
    const std::string& verdict = how.verdict;
    const double ambiguous = how.ambiguous_area;
    if (a.json) {
        auto j = nlohmann::ordered_json::parse(report_json(in.report));
        j.update(nlohmann::ordered_json{{"welded_vertices", in.welded_vertices}, {"dropped_faces", in.dropped_faces},
                                        {"flipped", in.flipped}, {"read_as", verdict}, {"ambiguous_area", ambiguous},
                                        {"repairs", reading}, {"crossing_pairs", how.crossing_pairs},
                                        {"stacked_pairs", how.stacked_pairs}, {"shells_inside", how.shells_inside}});
        std::printf("%s\n", j.dump().c_str());
    } else {
        std::printf("file:                  %s\n%s", a.input.c_str(), format_report(in.report).c_str());
        if (in.welded_vertices) std::printf("welded vertices:       %zu\n", in.welded_vertices);
        if (in.dropped_faces) std::printf("dropped faces:         %zu (collapsed after welding)\n", in.dropped_faces);
        if (in.flipped) std::printf("orientation:           was inverted; reported after flipping outward\n");
        std::printf("crossing face pairs:   %zu\nfaces lying on faces:  %zu pairs\nshells inside others:  %zu\n", how.crossing_pairs,
                    how.stacked_pairs, how.shells_inside);
        if (!verdict.empty()) std::printf("read as:               %s\n", verdict.c_str());
        for (const std::string& line : reading) std::printf("  %s\n", line.c_str());
    }
    return 0;
}

//! An empty inward offset means the part vanished; a defective one is written only with --keep-defective.
void require_result(const OffsetResult& r, double distance, const char* what_option, const Args& a)
{
    const std::string what = defect_of(r, distance, what_option);
    if (what.empty()) return;
    if (r.mesh.num_triangles() == 0) throw InputError(ExitCode::bad_distance, what);
    if (!a.keep_defective) throw InputError(ExitCode::defective_result, what + " (not written; --keep-defective writes it)");
    write_mesh(r.mesh, a.output);
    throw InputError(ExitCode::defective_result, what + " (written anyway: --keep-defective)");
}

int run_offset(const Args& a, bool sheet = false)
{
    TerminalProgress progress;
    const Hooks hooks = terminal_hooks(a, progress); // first: its device probe runs beside the reading
    Prepared p = prepare_offset(a, "", sheet);
    const ThreadLimit limit(a.threads, "--threads");
    const OffsetResult r = offset_mesh(p.in.mesh, p.options, hooks);
    if (!a.stats.empty()) write_text_atomic(a.stats, r.stats.json());
    require_result(r, p.options.distance, "--distance", a);
    write_mesh(r.mesh, a.output);
    if (!a.render.empty()) {
        // The smaller body goes inside the translucent larger one.
        cli::RenderArgs ra;
        ra.view = a.view, ra.size = a.size;
        const bool inward = p.options.distance < 0;
        ra.overlay = inward ? &r.mesh : sheet ? nullptr : &p.in.mesh;
        cli::render_png(inward ? p.in.mesh : r.mesh, a.render, ra);
    }
    if (!a.quiet) {
        std::string checked = "not checked";
        if (r.stats.checked) {
            char c[96];
            std::snprintf(c, sizeof c, "checked: within %.2f t%s", r.stats.check_deviation / r.stats.tolerance,
                          r.stats.kept_round ? (", repaired in " + std::to_string(r.stats.kept_round) + " round" +
                                                (r.stats.kept_round == 1 ? "" : "s")).c_str() : "");
            checked = c;
        }
        std::fprintf(stderr, "meshoffset: wrote %s (%zu triangles, %zu component%s, %s, %.2f s)\n", a.output.c_str(),
                     r.mesh.num_triangles(), r.stats.components, r.stats.components == 1 ? "" : "s", checked.c_str(),
                     r.stats.seconds);
    }
    return 0;
}

int run_hollow(const Args& a)
{
    const cli::DistanceArg wall = cli::parse_distance(a.wall, "--wall");
    if (!(wall.value > 0)) throw InputError(ExitCode::bad_distance, "--wall must be > 0");
    Args inner_args = a;
    inner_args.distance = "-" + a.wall; // the inner wall is the inward offset of the outer surface
    TerminalProgress progress;
    const Hooks hooks = terminal_hooks(a, progress);
    Prepared p = prepare_offset(inner_args, "");
    const ThreadLimit limit(a.threads, "--threads");
    Mesh outer = p.in.mesh;
    if (!a.distance.empty()) {
        OffsetOptions o = p.options;
        o.distance = cli::resolve_distance(cli::parse_distance(a.distance, "--distance"), p.in.report.box.diagonal(), a.force,
                                           "--distance");
        OffsetResult r = offset_mesh(outer, o, hooks);
        require_result(r, o.distance, "--distance", a);
        outer = std::move(r.mesh);
    }
    const OffsetResult inner = offset_mesh(outer, p.options, hooks);
    if (!a.stats.empty()) write_text_atomic(a.stats, inner.stats.json());
    require_result(inner, p.options.distance, "--wall", a);
    const Mesh shell = hollow_shell(outer, inner.mesh);
    write_mesh(shell, a.output);
    if (!a.quiet)
        std::fprintf(stderr, "meshoffset: wrote %s (%zu triangles; cavity of %zu component%s)\n", a.output.c_str(),
                     shell.num_triangles(), inner.stats.components, inner.stats.components == 1 ? "" : "s");
    return 0;
}

int run_cloud(const Args& a)
{
    TerminalProgress progress;
    const Hooks hooks = terminal_hooks(a, progress);
    Prepared p = prepare_offset(a, "ply");
    const ThreadLimit limit(a.threads, "--threads");
    p.options.check = false; // no mesh to check: the check's reference points are not wanted
    const CloudResult r = make_offset_cloud(p.in.mesh, p.options, hooks);
    if (!a.stats.empty()) write_text_atomic(a.stats, r.stats.json());
    write_text_atomic(a.output, cloud_ply(r.cloud));
    return 0;
}

int run_eval(const Args& a)
{
    const Targets targets = parse_targets(a);
    LoadResult in = load_mesh(a.input);
    // A sheet with no inside was thickened: distances to S are distances to its two-sided
    // surface. A mesh with boundary edges that bounds a solid (cracks, holes) is read as offset
    // reads it.
    naming_input(a.input, [&] { read_as_evaluated(in.mesh, in.report, a.strict); });
    LoadResult off = load_mesh(a.output);
    // Measured as written: an output turned inside out is reported so, not turned back.
    if (off.flipped) off.mesh = reversed(std::move(off.mesh));
    OffsetOptions o;
    resolve_targets(targets, a, in.report.box.diagonal(), o);
    const ThreadLimit limit(a.threads, "--threads");
    const EvalResult r =
        evaluate_offset(in.mesh, off.mesh, {.distance = o.distance, .spacing = a.resolution, .tolerance = o.tolerance});
    if (a.json) {
        std::printf("%s\n", r.json().c_str());
    } else {
        std::printf("hausdorff:          %.3g (%.3g of the diagonal)\n", r.hausdorff(), r.hausdorff() / r.diagonal);
        std::printf("  output -> true:   %.3g at (%.6g, %.6g, %.6g)\n", r.out_to_true, r.worst_output.x, r.worst_output.y,
                    r.worst_output.z);
        std::printf("  true -> output:   %.3g at (%.6g, %.6g, %.6g)\n", r.true_to_out, r.worst_reference.x,
                    r.worst_reference.y, r.worst_reference.z);
        std::printf("crease error:       %.3g (%.3g of the diagonal, %zu crease samples)\n", r.crease_error,
                    r.crease_error / r.diagonal, r.crease_samples);
        std::printf("mean |dist - d|:    %.3g\n", r.mean_abs_error);
        std::printf("boundary edges:     %zu\nnon-manifold:       %zu edges, %zu vertices\n", r.boundary_edges,
                    r.nonmanifold_edges, r.nonmanifold_vertices);
        std::printf("smallest angle:     %.2f deg (%zu triangles below %.0f deg)\n", r.min_angle_deg, r.slivers, kSliverAngleDeg);
        std::printf("orientation:        %s\nself-intersections: %zu\ncomponents:         %zu\neuler:              %ld\n",
                    r.inconsistent_edges == 0 && r.volume > 0 ? "consistent, outward" : "BROKEN",
                    r.self_intersections, r.components, r.euler);
    }
    return 0;
}

int run_render(const Args& a)
{
    LoadResult in = load_mesh(a.input);
    if (in.report.nonfinite_vertices) require_closed_manifold(in.report); // throws the NaN message
    check_output_path(a.output, a.input, "png");
    cli::check_render_args(a.view, a.size);
    cli::RenderArgs ra;
    ra.view = a.view, ra.size = a.size;
    LoadResult overlay, reference;
    if (!a.overlay.empty()) {
        overlay = load_mesh(a.overlay);
        ra.overlay = &overlay.mesh;
    }
    if (a.error_map) {
        if (a.reference.empty() || a.distance.empty())
            throw InputError(ExitCode::usage, "--error-map needs --reference INPUT and --distance D");
        reference = load_mesh(a.reference);
        ra.reference = &reference.mesh;
        ra.distance = cli::resolve_distance(cli::parse_distance(a.distance, "--distance"), reference.report.box.diagonal(),
                                            a.force, "--distance");
        if (!a.tolerance.empty())
            ra.error_scale = cli::resolve_distance(cli::parse_distance(a.tolerance, "--scale"),
                                                   reference.report.box.diagonal(), false, "--scale");
    }
    cli::render_png(in.mesh, a.output, ra);
    return 0;
}

int run_profile(const Args& a)
{
    const Targets targets = parse_targets(a);
    LoadResult in = load_mesh(a.input);
    read_solid(in, a);
    OffsetOptions o;
    resolve_targets(targets, a, in.report.box.diagonal(), o);
    o.seed = a.seed;
    const ThreadLimit limit(a.threads, "--threads");
    if (o.distance < 0) throw InputError(ExitCode::usage, "profile-prefilter takes an outward (positive) distance");
    const SheetCloud sc = make_sheet_cloud(in.mesh, o);
    const TriangleTree grid(in.mesh);
    const TrimOptions rule{.distance = sc.distance, .slack = sc.trim_slack, .search = sc.spacing, .gather = sc.gather};
    using clock = std::chrono::steady_clock;
    auto t0 = clock::now();
    const TrimResult truth = trim_exact(grid, sc.cloud, {}, rule);
    const double exact_s = std::chrono::duration<double>(clock::now() - t0).count();
    const MeshTopology topo = build_topology(in.mesh);
    const render::SurfelResult pf = render::run_surfel_prefilter(
        sc.cloud,
        {.distance = sc.distance, .spacing = sc.dense_spacing, .slack = sc.trim_slack, .mesh = &in.mesh, .topology = &topo},
        {.backend = a.backend, .views = a.views});
    if (!pf.outcome.error.empty()) throw InputError(ExitCode::usage, "prefilter: " + pf.outcome.error);
    t0 = clock::now();
    const TrimResult rest = trim_exact(grid, sc.cloud, pf.outcome.surely_valid, rule);
    const double rest_s = std::chrono::duration<double>(clock::now() - t0).count();
    size_t found = 0, false_pos = 0;
    for (size_t i = 0; i < sc.cloud.size(); ++i) {
        if (!pf.outcome.surely_valid[i]) continue;
        if (truth.valid[i]) ++found;
        else ++false_pos;
    }
    const double recall = truth.valid_count ? double(found) / double(truth.valid_count) : 1.0;
    const double saving = exact_s - (pf.seconds + rest_s);
    const size_t left = sc.cloud.size() - found - false_pos;
    if (a.json) {
        nlohmann::ordered_json j = {{"backend", pf.outcome.backend}, {"views", a.views}, {"points", sc.cloud.size()},
                                    {"valid_points", truth.valid_count}, {"recall", recall}, {"false_positives", false_pos},
                                    {"points_left_for_exact_trim", left}, {"render_s", pf.seconds - pf.readback_seconds},
                                    {"readback_s", pf.readback_seconds}, {"exact_trim_s", exact_s},
                                    {"exact_trim_rest_s", rest_s}, {"net_saving_s", saving},
                                    {"per_view", nlohmann::ordered_json::array()}};
        for (const auto& v : pf.views)
            j["per_view"].push_back({{"direction", v.direction}, {"tested", v.tested}, {"accepted", v.accepted},
                                     {"seconds", v.seconds}, {"readback_s", v.readback_seconds}});
        std::printf("%s\n", j.dump().c_str());
    } else {
        std::printf("backend %s, %d views, %zu points, %zu valid\n", pf.outcome.backend.c_str(), a.views, sc.cloud.size(),
                    truth.valid_count);
        for (const auto& v : pf.views)
            std::printf("  view %s  tested %8zu  newly accepted %8zu  %.3f s\n", v.direction.c_str(), v.tested, v.accepted,
                        v.seconds);
        std::printf("recall %.4f   false positives %zu   left for exact trim %zu\n", recall, false_pos, left);
        std::printf("prefilter %.3f s + exact trim of the rest %.3f s vs exact trim of all %.3f s: net saving %+.3f s\n",
                    pf.seconds, rest_s, exact_s, saving);
    }
    return false_pos ? int(ExitCode::internal) : 0;
}

int run_shape(const Args& a)
{
    check_output_path(a.output, "");
    write_mesh(shapes::by_name(a.shape), a.output);
    return 0;
}

int run_device(const Args& a)
{
    const auto probe = render::probe_vulkan();
    if (!probe.ok) throw InputError(ExitCode::internal, "Vulkan: " + probe.error);
    if (a.json)
        std::printf("%s\n", nlohmann::ordered_json{{"name", probe.device.name}, {"type", probe.device.type},
                                                  {"api", probe.device.api_version}, {"gpu", probe.device.is_gpu},
                                                  {"float64", probe.device.float64}}
                                 .dump()
                                 .c_str());
    else
        std::printf("%s (%s, Vulkan %s%s)\n", probe.device.name.c_str(), probe.device.type.c_str(),
                    probe.device.api_version.c_str(), probe.device.float64 ? "" : ", no shaderFloat64");
    return 0;
}

//! The options `offset` and `cloud` share.
//! \param distance_help with \p distance_required false, the help of an optional --distance
void add_offset_options(CLI::App* sub, Args& a, bool distance_required = true, const char* distance_help = nullptr)
{
    auto* d = sub->add_option("-d,--distance", a.distance,
                              distance_help ? distance_help
                                            : "offset distance, absolute or a percentage of the bbox diagonal (\"2%\"); "
                                              "negative: inward");
    if (distance_required) d->required();
    sub->add_option("-t,--tolerance", a.tolerance, "accuracy promise (Hausdorff to the true offset), absolute or \"0.1%\"; "
                                                   "default 0.1% of the bbox diagonal");
    sub->add_option("--resolution", a.resolution, "point spacing r in world units (overrides the one from the tolerance)");
    sub->add_option("--threads", a.threads, "worker threads (default: all cores); output does not depend on it");
    sub->add_option("--seed", a.seed, "seed of the randomised stages; same seed, same output");
    sub->add_option("--stats", a.stats, "write per-stage statistics as JSON to this file");
    sub->add_flag("--force", a.force, "accept a distance larger than 10x the bbox diagonal");
    sub->add_flag("-q,--quiet", a.quiet, "no progress lines");
    sub->add_option("--prefilter", a.prefilter,
                    "surfel prefilter before exact trimming: auto (Vulkan on a real GPU, otherwise off), vulkan, cpu; "
                    "the output is the same either way, only the time differs");
    sub->add_flag("--no-prefilter", a.no_prefilter, "trim every point exactly (same output)");
}

//! What offset and thicken do with their result.
void add_result_options(CLI::App* sub, Args& a, const char* render_help)
{
    sub->add_flag("--keep-defective", a.keep_defective,
                  "write the result even if it fails its checks (watertight, within the tolerance); exit 9 all the same");
    sub->add_flag("--strict", a.strict,
                  "refuse anything but a clean closed 2-manifold (default: repair what can be repaired, read the solid "
                  "by its winding number, say what was done)");
    sub->add_flag("--no-check", a.no_check,
                  "skip the output check (every triangle within t of the offset and outside the solid, every point of "
                  "the offset within t of the mesh, no crossing triangles) and its repair");
    sub->add_option("--render", a.render, render_help);
    sub->add_option("--view", a.view, "view of --render: iso, x, y, z, -x, -y, -z");
    sub->add_option("--size", a.size, "size of --render, WIDTHxHEIGHT");
}

} // namespace

namespace {

// Page faults: on the virtual machines measured each costs some 15 us, and the pipeline's large
// arrays, allocated stage after stage, made them a quarter to a third of the run (rotor at
// 1 %: 3.0 s against 2.0 s). glibc reads its allocator's tunables only as a program starts: with
// none given, the tool starts itself again with transparent huge pages for the heap (one fault
// per 2 MiB), large blocks from the heap, freed memory kept there for reuse, and one heap for
// all threads (a worker's own heap had its blocks fresh: the sample part's ball pivoting on two
// threads 67 -> 58 ms with one). Any GLIBC_TUNABLES of the caller's, even empty, is left as it is.
void restart_with_allocator_tunables(char** argv)
{
    if (std::getenv("GLIBC_TUNABLES")) return;
    setenv("GLIBC_TUNABLES",
           "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=1073741824:"
           "glibc.malloc.arena_max=1",
           1);
    execv("/proc/self/exe", argv);
    unsetenv("GLIBC_TUNABLES"); // not restarted: go on as we are
}

} // namespace

int main(int argc, char** argv)
{
    restart_with_allocator_tunables(argv);
    CLI::App app{"meshoffset: the offset of a closed triangle mesh at distance d (outward, or inward when d < 0),\n"
                 "with sharp creases kept; also hollowing and thickening of open sheets. Samples the offset\n"
                 "sheets, trims them exactly, and triangulates the cloud by rolling a ball inside the offset\n"
                 "solid (interior ball pivoting).",
                 "meshoffset"};
    app.footer(cli::kExitCodes);
    app.require_subcommand(1);
    Args a;

    auto* info = app.add_subcommand("info", "Print the validation report of a mesh (.stl .obj .ply .off)");
    info->add_option("IN", a.input, "input mesh")->required();
    info->add_flag("--json", a.json, "print JSON instead of text");

    auto* off = app.add_subcommand("offset", "Offset a closed mesh by a distance: outward, or inward when it is negative");
    off->add_option("IN", a.input, "input mesh bounding a solid (.stl .obj .ply .off); several or overlapping shells, non-manifold places, cracks and flipped faces are repaired, each kind said in one warning line")->required();
    off->add_option("OUT", a.output, "output mesh; the extension picks the format")->required();
    add_offset_options(off, a);
    add_result_options(off, a, "also write a PNG of the result, the smaller body drawn inside the larger");

    auto* thicken = app.add_subcommand(
        "thicken", "Thicken an open sheet: the closed surface at distance D from it (both sides, half cylinders along "
                   "its boundary, spheres at its corners)");
    thicken->add_option("IN", a.input, "input sheet: a 2-manifold with boundary")->required();
    thicken->add_option("OUT", a.output, "output mesh")->required();
    add_offset_options(thicken, a, true, "distance D > 0, absolute or \"2%\" of the bbox diagonal");
    add_result_options(thicken, a, "also write a PNG of the result");

    auto* hollow = app.add_subcommand(
        "hollow", "Hollow a closed part: the outer surface (the input, or its offset by --distance) and an inner wall at "
                  "--wall inside it, facing the cavity, in one closed two-shell mesh");
    hollow->add_option("IN", a.input, "input mesh bounding a solid (read as offset reads it)")->required();
    hollow->add_option("OUT", a.output, "output mesh")->required();
    hollow->add_option("-w,--wall", a.wall, "wall thickness, absolute or \"1%\" of the bbox diagonal")->required();
    add_offset_options(hollow, a, false, "offset the outer surface outward by this first (default: the input itself)");

    auto* render = app.add_subcommand("render", "Write a shaded PNG of a mesh (headless Vulkan)");
    render->add_option("IN", a.input, "mesh to draw")->required();
    render->add_option("OUT", a.output, "output .png")->required();
    render->add_option("--view", a.view, "iso, x, y, z, -x, -y, -z (camera on that side)");
    render->add_option("--size", a.size, "WIDTHxHEIGHT, default 1024x768");
    render->add_option("--overlay", a.overlay, "another mesh (the input part) drawn opaque inside the translucent IN");
    render->add_flag("--error-map", a.error_map, "colour faces by | dist(face centre, reference) - d |, with a legend");
    render->add_option("--reference", a.reference, "the input part, for --error-map");
    render->add_option("-d,--distance", a.distance, "the offset distance, for --error-map");
    render->add_option("--scale", a.tolerance, "error shown as the top colour (default: the largest)");
    render->add_flag("--force", a.force, "accept a distance larger than 10x the diagonal");

    auto* cloud = app.add_subcommand("cloud", "Write the final offset point cloud (normals, crease tag) as PLY");
    cloud->add_option("IN", a.input, "input mesh")->required();
    cloud->add_option("OUT", a.output, "output .ply")->required();
    add_offset_options(cloud, a);

    auto* eval = app.add_subcommand("eval", "Measure an offset against the true one: Hausdorff, crease error, topology");
    eval->add_option("IN", a.input, "the input mesh")->required();
    eval->add_option("OFFSET", a.output, "the offset mesh to measure")->required();
    eval->add_option("-d,--distance", a.distance, "the offset distance, absolute or \"2%\"")->required();
    eval->add_option("--resolution", a.resolution, "reference sample spacing (default 2.5e-3 of the diagonal)");
    eval->add_option("-t,--tolerance", a.tolerance, "the tolerance the offset was made for (default 0.1% of the diagonal)");
    eval->add_option("--threads", a.threads, "worker threads");
    eval->add_flag("--json", a.json, "print JSON");
    eval->add_flag("--strict", a.strict, "refuse an input that is not a clean closed 2-manifold (default: read it as offset does)");
    eval->add_flag("--force", a.force, "accept a distance larger than 10x the bbox diagonal");

    auto* profile = app.add_subcommand("profile-prefilter",
                                       "Run the surfel prefilter and exact trimming on one offset cloud; report recall, false "
                                       "positives and the time saved (exit 1 if any false positive)");
    profile->add_option("IN", a.input, "input mesh")->required();
    profile->add_option("-d,--distance", a.distance, "offset distance, absolute or \"2%\"")->required();
    profile->add_option("-t,--tolerance", a.tolerance, "tolerance (default 0.1% of the diagonal)");
    profile->add_option("--views", a.views, "6, 14 or 26 view directions");
    profile->add_option("--backend", a.backend,
                        "vulkan (compute shader on the Vulkan device), cpu (TBB software splatter), or auto: vulkan "
                        "on a real GPU, cpu on lavapipe (measured faster there)");
    profile->add_option("--threads", a.threads, "worker threads");
    profile->add_option("--seed", a.seed, "sampling seed");
    profile->add_flag("--json", a.json, "print JSON");
    profile->add_flag("--force", a.force, "accept a distance larger than 10x the diagonal");

    auto* shape = app.add_subcommand("shape", "Write one of the built-in test shapes");
    std::string shape_names;
    for (const auto& n : shapes::names()) shape_names += (shape_names.empty() ? "" : ", ") + n;
    shape->add_option("NAME", a.shape, "one of: " + shape_names)->required();
    shape->add_option("OUT", a.output, "output mesh")->required();

    batch::Options bo;
    std::string shard;
    auto* bat = app.add_subcommand(
        "batch", "Offset every part of a manifest, each in its own process; resumable and shardable.\n"
                 "MANIFEST is CSV: input, distance[, tolerance[, output name]] per line (distance absolute or \"2%\";\n"
                 "relative inputs are found from the manifest's folder; # comments and an 'input,...' header are\n"
                 "skipped). Prints one JSON line per part, a table at the end, writes OUT_DIR/summary.jsonl;\n"
                 "exit 0 if every part is ok, 10 if some failed. Per-part logs and summaries: OUT_DIR/.batch/.");
    bat->add_option("MANIFEST", bo.manifest, "the CSV manifest")->required();
    bat->add_option("--out-dir", bo.out_dir, "folder for the results (created)")->required();
    bat->add_option("--jobs", bo.jobs, "parts run at once (default 1); each gets cores/jobs threads");
    bat->add_option("--shard", shard,
                    "I/N: take the parts whose index modulo N is I (0 <= I < N), for job arrays; the summary "
                    "is then summary.I-of-N.jsonl");
    bat->add_flag("--resume", bo.resume,
                  "skip parts whose output and summary exist and match the manifest line and the input's bytes");
    bat->add_flag("--eval", bo.eval, "run the evaluator on each result and put its figures in the summary");
    bat->add_flag("--render", bo.render, "write a PNG of each result next to it");
    bat->add_option("--part-timeout", bo.part_timeout, "seconds a part may take (offset and eval); 0 = no limit");
    bat->add_option("--part-memory", bo.part_memory, "MiB of address space a part may use; 0 = no limit");
    bat->add_option("--threads", bo.threads, "threads per part (default: cores / jobs)");
    bat->add_flag("-q,--quiet", bo.quiet, "no JSON lines or table");

    auto* device = app.add_subcommand("device", "Print the Vulkan device the prefilter and renders use");
    device->add_flag("--json", a.json, "print JSON");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        return 0;
    } catch (const CLI::CallForAllHelp&) {
        std::cout << app.help("", CLI::AppFormatMode::All);
        return 0;
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "meshoffset: %s (see meshoffset --help)\n", e.what());
        return int(ExitCode::usage);
    }

    try {
        if (info->parsed()) return run_info(a);
        if (off->parsed()) return run_offset(a);
        if (hollow->parsed()) return run_hollow(a);
        if (thicken->parsed()) return run_offset(a, true);
        if (cloud->parsed()) return run_cloud(a);
        if (eval->parsed()) return run_eval(a);
        if (render->parsed()) return run_render(a);
        if (profile->parsed()) return run_profile(a);
        if (shape->parsed()) return run_shape(a);
        if (device->parsed()) return run_device(a);
        if (bat->parsed()) {
            if (!shard.empty()) batch::parse_shard(shard, bo.shard, bo.shards);
            bo.self = std::filesystem::read_symlink("/proc/self/exe").string();
            return batch::run(bo);
        }
    } catch (const InputError& e) {
        std::fprintf(stderr, "meshoffset: %s\n", e.what());
        return int(e.code());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "meshoffset: internal error: %s\n", e.what());
        return int(ExitCode::internal);
    }
    return int(ExitCode::usage);
}
