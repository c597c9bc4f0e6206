// The volumetric baseline, the way users offset with OpenVDB: mesh -> narrow-band level set
// wide enough outside to hold the d isosurface -> mesh at isovalue d (adaptivity 0), quads split.
// Usage: vdb_offset IN OUT DISTANCE VOXEL   (world units). Prints one JSON line.
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <nlohmann/json.hpp>

#include "error.h"
#include "io/load_mesh.h"
#include "io/write_mesh.h"

using namespace meshoffset;

int main(int argc, char** argv)
{
    if (argc != 5) {
        std::fprintf(stderr, "usage: vdb_offset IN OUT DISTANCE VOXEL\n");
        return 2;
    }
    try {
        const double d = std::atof(argv[3]), voxel = std::atof(argv[4]);
        if (!(d > 0) || !(voxel > 0)) throw InputError(ExitCode::usage, "distance and voxel must be positive");
        const LoadResult in = load_mesh(argv[1]);
        openvdb::initialize();
        const auto t0 = std::chrono::steady_clock::now();
        auto xform = openvdb::math::Transform::createLinearTransform(voxel);
        std::vector<openvdb::Vec3s> points;
        std::vector<openvdb::Vec3I> tris;
        for (const auto& p : in.mesh.positions) points.push_back(xform->worldToIndex(openvdb::Vec3d(p.x, p.y, p.z)));
        for (const auto& t : in.mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
        const float exterior = float(d / voxel + 3), interior = 3.f; // band in voxels
        openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> mesh(points, tris);
        auto grid = openvdb::tools::meshToVolume<openvdb::FloatGrid>(mesh, *xform, exterior, interior);
        const auto t1 = std::chrono::steady_clock::now();
        std::vector<openvdb::Vec3s> out_points;
        std::vector<openvdb::Vec3I> out_tris;
        std::vector<openvdb::Vec4I> out_quads;
        openvdb::tools::volumeToMesh(*grid, out_points, out_tris, out_quads, d, 0.0);
        Mesh out;
        for (const auto& p : out_points) out.positions.emplace_back(p.x(), p.y(), p.z());
        // volumeToMesh winds faces for a level set's outside; ours are counter-clockwise seen from outside.
        for (const auto& t : out_tris) out.triangles.push_back({t[0], t[2], t[1]});
        for (const auto& q : out_quads) {
            out.triangles.push_back({q[0], q[2], q[1]});
            out.triangles.push_back({q[0], q[3], q[2]});
        }
        const auto t2 = std::chrono::steady_clock::now();
        write_mesh(out, argv[2]);
        using sec = std::chrono::duration<double>;
        const nlohmann::ordered_json j = {{"voxel", voxel}, {"distance", d}, {"to_volume_s", sec(t1 - t0).count()},
                                          {"to_mesh_s", sec(t2 - t1).count()}, {"seconds", sec(t2 - t0).count()},
                                          {"active_voxels", grid->activeVoxelCount()}, {"triangles", out.num_triangles()}};
        std::printf("%s\n", j.dump().c_str());
        return 0;
    } catch (const InputError& e) {
        std::fprintf(stderr, "vdb_offset: %s\n", e.what());
        return int(e.code());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vdb_offset: %s\n", e.what());
        return 1;
    }
}
