#include "triangle_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace meshoffset {
namespace {

// More cells than this cost more memory than they save in distance tests.
constexpr double kMaxCells = 8e6;

} // namespace

TriangleGrid::TriangleGrid(const Mesh& mesh, double cell) : mesh_(mesh), cell_(cell)
{
    Box box = bounding_box(mesh);
    glm::dvec3 ext = box.hi - box.lo;
    while ((ext.x / cell_ + 1) * (ext.y / cell_ + 1) * (ext.z / cell_ + 1) > kMaxCells) cell_ *= 1.5;
    origin_ = box.lo;
    for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, int(std::ceil(ext[a] / cell_)) + 1);
    const size_t ncell = size_t(dims_[0]) * dims_[1] * dims_[2];
    const size_t nt = mesh.triangles.size();
    lo_.resize(nt), hi_.resize(nt);
    std::vector<uint32_t> count(ncell + 1, 0);
    auto cell_range = [&](const glm::dvec3& lo, const glm::dvec3& hi, int r0[3], int r1[3]) {
        for (int a = 0; a < 3; ++a) {
            r0[a] = std::clamp(int(std::floor((lo[a] - origin_[a]) / cell_)), 0, dims_[a] - 1);
            r1[a] = std::clamp(int(std::floor((hi[a] - origin_[a]) / cell_)), 0, dims_[a] - 1);
        }
    };
    for (int pass = 0; pass < 2; ++pass) {
        for (uint32_t t = 0; t < nt; ++t) {
            const auto& tri = mesh.triangles[t];
            const glm::dvec3 a = mesh.positions[tri[0]], b = mesh.positions[tri[1]], c = mesh.positions[tri[2]];
            lo_[t] = glm::min(a, glm::min(b, c));
            hi_[t] = glm::max(a, glm::max(b, c));
            int r0[3], r1[3];
            cell_range(lo_[t], hi_[t], r0, r1);
            for (int z = r0[2]; z <= r1[2]; ++z)
                for (int y = r0[1]; y <= r1[1]; ++y)
                    for (int x = r0[0]; x <= r1[0]; ++x) {
                        const size_t id = x + size_t(dims_[0]) * (y + size_t(dims_[1]) * z);
                        if (pass == 0) ++count[id + 1];
                        else items_[count[id]++] = t;
                    }
        }
        if (pass == 0) {
            for (size_t i = 0; i < ncell; ++i) count[i + 1] += count[i];
            offsets_ = count;
            items_.resize(count[ncell]);
        }
    }
}

template <class F> bool TriangleGrid::visit(const glm::dvec3& p, double radius, F&& f) const
{
    int r0[3], r1[3];
    for (int a = 0; a < 3; ++a) {
        const double lo = (p[a] - radius - origin_[a]) / cell_, hi = (p[a] + radius - origin_[a]) / cell_;
        if (hi < 0 || lo >= dims_[a]) return false;
        r0[a] = std::max(0, int(std::floor(lo)));
        r1[a] = std::min(dims_[a] - 1, int(std::floor(hi)));
    }
    const double r2 = radius * radius;
    for (int z = r0[2]; z <= r1[2]; ++z)
        for (int y = r0[1]; y <= r1[1]; ++y)
            for (int x = r0[0]; x <= r1[0]; ++x) {
                const size_t id = x + size_t(dims_[0]) * (y + size_t(dims_[1]) * z);
                for (uint32_t k = offsets_[id]; k < offsets_[id + 1]; ++k) {
                    const uint32_t t = items_[k];
                    // A triangle listed in several visited cells is handled only in the first
                    // of them (its lowest cell inside the query range), so each is seen once.
                    const int fx = std::max(r0[0], int(std::floor((lo_[t].x - origin_.x) / cell_)));
                    const int fy = std::max(r0[1], int(std::floor((lo_[t].y - origin_.y) / cell_)));
                    const int fz = std::max(r0[2], int(std::floor((lo_[t].z - origin_.z) / cell_)));
                    if (fx != x || fy != y || fz != z) continue;
                    const glm::dvec3 q = glm::clamp(p, lo_[t], hi_[t]);
                    const glm::dvec3 dq = p - q;
                    if (glm::dot(dq, dq) > r2) continue;
                    const auto& tri = mesh_.triangles[t];
                    const ClosestPoint cp = closest_point_on_triangle(p, mesh_.positions[tri[0]], mesh_.positions[tri[1]],
                                                                      mesh_.positions[tri[2]]);
                    if (f(t, cp)) return true;
                }
            }
    return false;
}

int TriangleGrid::trim_class(const glm::dvec3& p, double deep, double limit, double radius, double cos_limit) const
{
    constexpr int kMax = 16;
    glm::dvec3 dirs[kMax];
    int n = 0;
    bool near = false;
    const double d2 = deep * deep, l2 = limit * limit, r2 = radius * radius;
    const bool is_deep = visit(p, std::max(radius, limit), [&](uint32_t, const ClosestPoint& cp) {
        if (cp.distance2 < d2) return true;
        if (cp.distance2 < l2) near = true;
        if (near || cp.distance2 > r2 || cp.distance2 == 0) return false;
        const glm::dvec3 u = (p - cp.point) / std::sqrt(cp.distance2);
        for (int i = 0; i < n; ++i)
            if (glm::dot(u, dirs[i]) < -cos_limit) near = true;
        if (n < kMax) dirs[n++] = u;
        return false;
    });
    return is_deep ? 0 : near ? 1 : 2;
}

} // namespace meshoffset
