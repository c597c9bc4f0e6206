#include "load_mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

// OpenMesh stays in this file and write_mesh.cpp.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "error.h"

namespace meshoffset {
namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

} // namespace

void silence_openmesh()
{
    // OpenMesh prints reader complaints on its own streams; we report through exceptions.
    static const bool once = [] {
        omerr().disable();
        omout().disable();
        omlog().disable();
        return true;
    }();
    (void)once;
}

namespace {

//! Coordinates that are NaN or Inf in the file itself. OpenMesh's readers silently drop faces
//! with such corners (or refuse the file), which would be reported as an open or corrupt mesh;
//! the user needs to hear the real cause.
size_t count_nonfinite_in_file(const std::string& path, const std::string& ext)
{
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    size_t count = 0;
    if (ext == "stl" && bytes.size() >= 84) {
        uint32_t n = 0;
        std::memcpy(&n, bytes.data() + 80, 4);
        if (bytes.size() == 84 + 50 * size_t(n)) {
            for (size_t t = 0; t < n; ++t)
                for (int k = 3; k < 12; ++k) {
                    float v;
                    std::memcpy(&v, bytes.data() + 84 + 50 * t + 4 * k, 4);
                    count += !std::isfinite(v);
                }
            return count;
        }
    }
    if (ext == "ply" && bytes.find("format ascii") == std::string::npos) return 0; // binary PLY: checked after reading
    const char* p = bytes.c_str();
    const char* end = p + bytes.size();
    while (p < end) {
        while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
        const char* tok = p;
        while (p < end && !std::isspace(static_cast<unsigned char>(*p))) ++p;
        if (p == tok) break;
        const char c = *tok == '-' || *tok == '+' ? tok[1] : tok[0];
        if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'n' || c == 'N' || c == 'i' || c == 'I')) continue;
        char* stop = nullptr;
        const double v = std::strtod(tok, &stop);
        if (stop == p && !std::isfinite(v)) ++count;
    }
    return count;
}

} // namespace

std::string file_extension(const std::string& path)
{
    std::string ext = std::filesystem::path(path).extension().string();
    if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

bool is_mesh_extension(const std::string& ext)
{
    return ext == "stl" || ext == "obj" || ext == "ply" || ext == "off";
}

size_t weld_exact(Mesh& mesh, size_t* dropped_faces)
{
    const size_t n = mesh.positions.size();
    std::vector<uint32_t> order(n);
    for (uint32_t i = 0; i < n; ++i) order[i] = i;
    auto less = [&](uint32_t a, uint32_t b) {
        const auto &p = mesh.positions[a], &q = mesh.positions[b];
        if (p.x != q.x) return p.x < q.x;
        if (p.y != q.y) return p.y < q.y;
        if (p.z != q.z) return p.z < q.z;
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<uint32_t> rep(n);
    for (size_t i = 0; i < n; ++i) {
        const bool same = i > 0 && mesh.positions[order[i]] == mesh.positions[order[i - 1]];
        rep[order[i]] = same ? rep[order[i - 1]] : order[i];
    }
    std::vector<std::array<uint32_t, 3>> tris;
    tris.reserve(mesh.triangles.size());
    size_t dropped = 0;
    for (auto t : mesh.triangles) {
        for (auto& v : t) v = rep[v];
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            ++dropped;
            continue;
        }
        tris.push_back(t);
    }
    // Compact in first-use order so the numbering follows the file.
    std::vector<uint32_t> remap(n, kNone);
    std::vector<glm::dvec3> pos;
    size_t merged = 0;
    for (size_t v = 0; v < n; ++v) merged += rep[v] != v;
    for (auto& t : tris)
        for (auto& v : t) {
            if (remap[v] == kNone) {
                remap[v] = static_cast<uint32_t>(pos.size());
                pos.push_back(mesh.positions[v]);
            }
            v = remap[v];
        }
    mesh.positions = std::move(pos);
    mesh.triangles = std::move(tris);
    if (dropped_faces) *dropped_faces = dropped;
    return merged;
}

LoadResult load_mesh(const std::string& path)
{
    silence_openmesh();
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(ExitCode::input_missing, "input file not found: " + path);
    if (fs::is_directory(path, ec)) throw InputError(ExitCode::input_missing, "input is a directory: " + path);
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw InputError(ExitCode::input_missing, "cannot open input file: " + path);
    }
    const std::string ext = file_extension(path);
    if (!is_mesh_extension(ext))
        throw InputError(ExitCode::input_corrupt,
                         "unknown mesh format '." + ext + "' of " + path + " (supported: .stl .obj .ply .off)");
    if (fs::file_size(path, ec) == 0) throw InputError(ExitCode::input_corrupt, "input file is empty: " + path);

    if (const size_t bad = count_nonfinite_in_file(path, ext))
        throw InputError(ExitCode::input_nonfinite,
                         path + " has " + std::to_string(bad) + " NaN or Inf coordinates");

    OmMesh om;
    OpenMesh::IO::Options opt;
    bool ok = false;
    try {
        ok = OpenMesh::IO::read_mesh(om, path, opt);
    } catch (const std::exception&) {
        ok = false;
    }
    if (!ok) throw InputError(ExitCode::input_corrupt, "cannot parse " + path + " as ." + ext + " (corrupt or truncated)");

    LoadResult res;
    Mesh& mesh = res.mesh;
    mesh.positions.reserve(om.n_vertices());
    for (auto v : om.vertices()) {
        const auto& p = om.point(v);
        mesh.positions.emplace_back(p[0], p[1], p[2]);
    }
    for (auto f : om.faces()) {
        std::vector<uint32_t> loop;
        for (auto v : om.fv_range(f)) loop.push_back(static_cast<uint32_t>(v.idx()));
        for (size_t i = 1; i + 1 < loop.size(); ++i) mesh.triangles.push_back({loop[0], loop[i], loop[i + 1]});
    }
    if (mesh.triangles.empty()) throw InputError(ExitCode::input_corrupt, "no triangles in " + path);
    // OpenMesh splits faces it cannot attach manifoldly onto duplicated vertices; welding by
    // exact position undoes that, so validation sees the file's real topology.
    res.welded_vertices = weld_exact(mesh, &res.dropped_faces);
    if (mesh.triangles.empty()) throw InputError(ExitCode::input_corrupt, "all faces of " + path + " are degenerate");
    res.report = validate_mesh(mesh);
    const MeshReport& r = res.report;
    if (r.nonfinite_vertices == 0 && r.closed() && r.manifold() && r.oriented() && r.signed_volume < 0) {
        for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
        res.flipped = true;
        res.report = validate_mesh(mesh);
    }
    return res;
}

} // namespace meshoffset
