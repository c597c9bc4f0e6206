#include "io/load_mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "error.h"
#include "io/read_formats.h"

namespace meshoffset {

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

    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        if (in.bad()) throw InputError(ExitCode::input_missing, "cannot read input file: " + path);
    }
    LoadResult res = prepare_mesh(parse_mesh(bytes, ext, path), path);
    if (ext == "stl") res.welded_vertices = 0; // STL shares no corners: welding them is reading it, not a repair
    return res;
}

LoadResult prepare_mesh(Mesh mesh, const std::string& name)
{
    LoadResult res;
    res.mesh = std::move(mesh);
    // STL lists every corner of every triangle, and other writers split vertices along seams:
    // welding by exact position lets validation see the real topology.
    res.welded_vertices = weld_exact(res.mesh, &res.dropped_faces);
    if (res.mesh.triangles.empty()) throw InputError(ExitCode::input_corrupt, "all faces of " + name + " are degenerate");
    res.report = validate_mesh(res.mesh);
    const MeshReport& r = res.report;
    if (r.nonfinite_vertices == 0 && r.closed() && r.manifold() && r.oriented() && r.signed_volume < 0) {
        res.mesh = reversed(std::move(res.mesh));
        res.flipped = true;
        res.report = validate_mesh(res.mesh);
    }
    return res;
}

} // namespace meshoffset
