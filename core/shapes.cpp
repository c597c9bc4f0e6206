#include "shapes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "io/load_mesh.h"

namespace meshoffset::shapes {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<double> linspace(double a, double b, int cells)
{
    std::vector<double> v(cells + 1);
    for (int i = 0; i <= cells; ++i) v[i] = a + (b - a) * i / cells;
    v[cells] = b;
    return v;
}

} // namespace

Mesh grid_solid(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& zs,
                const std::vector<char>& occupied)
{
    const int n[3] = {int(xs.size()) - 1, int(ys.size()) - 1, int(zs.size()) - 1};
    auto occ = [&](int i, int j, int k) {
        if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) return false;
        return occupied[i + n[0] * (j + n[1] * k)] != 0;
    };
    auto node = [&](int i, int j, int k) { return uint32_t(i + (n[0] + 1) * (j + (n[1] + 1) * k)); };
    Mesh m;
    m.positions.resize(size_t(n[0] + 1) * (n[1] + 1) * (n[2] + 1));
    for (int k = 0; k <= n[2]; ++k)
        for (int j = 0; j <= n[1]; ++j)
            for (int i = 0; i <= n[0]; ++i) m.positions[node(i, j, k)] = {xs[i], ys[j], zs[k]};
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                if (!occ(i, j, k)) continue;
                const int c[3] = {i, j, k};
                for (int a = 0; a < 3; ++a)
                    for (int s = 0; s < 2; ++s) {
                        int nb[3] = {c[0], c[1], c[2]};
                        nb[a] += s ? 1 : -1;
                        if (occ(nb[0], nb[1], nb[2])) continue;
                        const int b = (a + 1) % 3, e = (a + 2) % 3;
                        // Corners in (b, e): (0,0) (1,0) (1,1) (0,1) wind around +axis a.
                        const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
                        uint32_t q[4];
                        for (int r = 0; r < 4; ++r) {
                            int p[3] = {c[0], c[1], c[2]};
                            p[a] += s;
                            p[b] += du[r];
                            p[e] += dv[r];
                            q[r] = node(p[0], p[1], p[2]);
                        }
                        if (s) {
                            m.triangles.push_back({q[0], q[1], q[2]});
                            m.triangles.push_back({q[0], q[2], q[3]});
                        } else {
                            m.triangles.push_back({q[0], q[2], q[1]});
                            m.triangles.push_back({q[0], q[3], q[2]});
                        }
                    }
            }
    weld_exact(m); // drops unreferenced nodes
    return m;
}

Mesh box(glm::dvec3 lo, glm::dvec3 hi) { return grid_solid({lo.x, hi.x}, {lo.y, hi.y}, {lo.z, hi.z}, {1}); }

Mesh cube(double edge) { return box({0, 0, 0}, {edge, edge, edge}); }

Mesh box_with_hole()
{
    std::vector<char> occ(9, 1);
    occ[4] = 0;
    return grid_solid({0, 0.3, 0.7, 1}, {0, 0.3, 0.7, 1}, {0, 0.4}, occ);
}

Mesh l_block()
{
    // cells (i, k) in x-z; the cell at x in [0.5,1], z in [0.5,1] is removed.
    std::vector<char> occ = {1, 1, 1, 0};
    return grid_solid({0, 0.5, 1}, {0, 1}, {0, 0.5, 1}, occ);
}

Mesh staircase()
{
    std::vector<char> occ(27, 0);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) occ[i + 3 * (j + 3 * k)] = i + j + k <= 3;
    const auto g = linspace(0, 0.9, 3);
    return grid_solid(g, g, g, occ);
}

Mesh slot_block(double width)
{
    std::vector<char> occ = {1, 1, 1, 1, 0, 1};
    return grid_solid({0, 0.4, 0.4 + width, 0.8 + width}, {0, 1}, {0, 0.3, 0.8}, occ);
}

Mesh two_cubes(double gap)
{
    std::vector<char> occ = {1, 0, 1};
    return grid_solid({0, 1, 1 + gap, 2 + gap}, {0, 1}, {0, 1}, occ);
}

Mesh box_with_cavity()
{
    std::vector<char> occ(27, 1);
    occ[13] = 0;
    const auto g = linspace(0, 1, 3);
    return grid_solid(g, g, g, occ);
}

Mesh cylinder(int segments, double radius, double height)
{
    Mesh m;
    for (int z = 0; z < 2; ++z)
        for (int i = 0; i < segments; ++i) {
            const double a = 2 * kPi * i / segments;
            m.positions.push_back({radius * std::cos(a), radius * std::sin(a), z * height});
        }
    const uint32_t bottom = uint32_t(m.positions.size());
    m.positions.push_back({0, 0, 0});
    m.positions.push_back({0, 0, height});
    const uint32_t top = bottom + 1, s = uint32_t(segments);
    for (uint32_t i = 0; i < s; ++i) {
        const uint32_t j = (i + 1) % s;
        m.triangles.push_back({i, j, s + j});
        m.triangles.push_back({i, s + j, s + i});
        m.triangles.push_back({bottom, j, i});
        m.triangles.push_back({top, s + i, s + j});
    }
    return m;
}

Mesh icosphere(int subdivisions, double radius)
{
    const double t = (1 + std::sqrt(5.0)) / 2;
    Mesh m;
    m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                   {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                   {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                   {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (auto& p : m.positions) p = glm::normalize(p);
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            const uint32_t id = uint32_t(m.positions.size());
            m.positions.push_back(glm::normalize(m.positions[a] + m.positions[b]));
            mid.emplace(key, id);
            return id;
        };
        std::vector<std::array<uint32_t, 3>> next;
        for (const auto& f : m.triangles) {
            const uint32_t a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
            next.push_back({f[0], a, c});
            next.push_back({f[1], b, a});
            next.push_back({f[2], c, b});
            next.push_back({a, b, c});
        }
        m.triangles = std::move(next);
    }
    for (auto& p : m.positions) p *= radius;
    return m;
}

Mesh golf_ball(int dimples, int frequency)
{
    const Mesh ico = icosphere(0, 1.0);
    Mesh m;
    const int n = frequency;
    for (const auto& f : ico.triangles) {
        const glm::dvec3 A = ico.positions[f[0]], B = ico.positions[f[1]], C = ico.positions[f[2]];
        auto node = [&](int i, int j) { return uint32_t(m.positions.size() - size_t((n + 1) * (n + 2) / 2) +
                                                        size_t(i * (n + 1) - i * (i - 1) / 2 + j)); };
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j)
                // Rounded so that the copies on an edge shared by two faces weld exactly.
                m.positions.push_back(glm::round(1e12 * glm::normalize(A + (double(i) / n) * (B - A) +
                                                                        (double(j) / n) * (C - A))) * 1e-12);
        for (int i = 0; i < n; ++i)
            for (int j = 0; i + j < n; ++j) {
                m.triangles.push_back({node(i, j), node(i + 1, j), node(i, j + 1)});
                if (i + j + 1 < n) m.triangles.push_back({node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)});
            }
    }
    weld_exact(m);
    // Dimple centres on a Fibonacci lattice; each cap's angular radius a little under half the
    // mean spacing, its depth 0.13 of its rim radius (a real ball: 0.25 mm deep, 1.9 mm rim).
    std::vector<glm::dvec3> centre(static_cast<size_t>(dimples));
    const double golden = kPi * (3 - std::sqrt(5.0));
    for (int k = 0; k < dimples; ++k) {
        const double z = 1 - (2 * k + 1.0) / dimples, rho = std::sqrt(1 - z * z);
        centre[size_t(k)] = {rho * std::cos(golden * k), rho * std::sin(golden * k), z};
    }
    const double alpha = 0.45 * std::sqrt(4 * kPi / dimples);
    const double a = std::sin(alpha), h = 0.13 * a, R = (a * a + h * h) / (2 * h);
    const double cos_alpha = std::cos(alpha);
    for (auto& p : m.positions) {
        // Nearest centre by its latitude band: the lattice's z is uniform in k.
        const int k0 = int((1 - p.z) * dimples / 2);
        for (int k = std::max(0, k0 - 60); k < std::min(dimples, k0 + 60); ++k) {
            const glm::dvec3& c = centre[size_t(k)];
            if (glm::dot(p, c) <= cos_alpha) continue;
            // The dimple sphere: centre on the axis through c, through the rim, depth h at c.
            const glm::dvec3 o = c * (1 - h + R);
            // p moved along itself to |s p - o| = R, the root nearer the unit sphere.
            const double b = glm::dot(p, o), disc = b * b - (glm::dot(o, o) - R * R);
            p *= b - std::sqrt(std::max(0.0, disc));
            break;
        }
    }
    for (auto& p : m.positions) p *= 0.5;
    return m;
}

Mesh torus(double major, double minor, int nu, int nv)
{
    Mesh m;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
            const double rr = major + minor * std::cos(v);
            m.positions.push_back({rr * std::cos(u), rr * std::sin(u), minor * std::sin(v)});
        }
    auto id = [&](int i, int j) { return uint32_t((i % nu) * nv + (j % nv)); };
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return m;
}

Mesh washer(double outer, double inner, double height, int segments)
{
    Mesh m;
    const uint32_t s = uint32_t(segments);
    // Vertex (ring, level, i): ring 0 outer, 1 inner; level 0 bottom, 1 top.
    auto id = [&](uint32_t ring, uint32_t level, uint32_t i) { return (ring * 2 + level) * s + i % s; };
    for (int ring = 0; ring < 2; ++ring)
        for (int level = 0; level < 2; ++level)
            for (int i = 0; i < segments; ++i) {
                const double a = 2 * kPi * i / segments, rad = ring ? inner : outer;
                m.positions.push_back({rad * std::cos(a), rad * std::sin(a), level * height});
            }
    auto quad = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
    };
    for (uint32_t i = 0; i < s; ++i) {
        quad(id(0, 0, i), id(0, 0, i + 1), id(0, 1, i + 1), id(0, 1, i)); // outer wall, facing out
        quad(id(1, 0, i), id(1, 1, i), id(1, 1, i + 1), id(1, 0, i + 1)); // inner wall, facing the axis
        quad(id(0, 1, i), id(0, 1, i + 1), id(1, 1, i + 1), id(1, 1, i)); // top
        quad(id(0, 0, i), id(1, 0, i), id(1, 0, i + 1), id(0, 0, i + 1)); // bottom
    }
    return m;
}

Mesh torus_knot(int p, int q, double tube, int nu, int nv)
{
    // The (p, q) knot on the torus of radii 0.5 and 0.2; the cross-section frame is the torus
    // normal there (perpendicular to the curve, which lies on the torus) and its cross product
    // with the tangent: periodic, so the tube closes without a twist.
    const double big = 0.5, small = 0.2;
    auto curve = [&](double s) {
        const double rr = big + small * std::cos(q * s);
        return glm::dvec3(rr * std::cos(p * s), rr * std::sin(p * s), small * std::sin(q * s));
    };
    Mesh m;
    for (int i = 0; i < nu; ++i) {
        const double s = 2 * kPi * i / nu, h = 1e-6;
        const glm::dvec3 c = curve(s), tangent = glm::normalize(curve(s + h) - curve(s - h));
        const glm::dvec3 n = glm::normalize(glm::dvec3(std::cos(q * s) * std::cos(p * s), std::cos(q * s) * std::sin(p * s), std::sin(q * s)));
        const glm::dvec3 b = glm::cross(tangent, n);
        for (int j = 0; j < nv; ++j) {
            const double v = 2 * kPi * j / nv;
            m.positions.push_back(c + tube * (std::cos(v) * n + std::sin(v) * b));
        }
    }
    auto id = [&](int i, int j) { return uint32_t((i % nu) * nv + (j % nv)); };
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) { // v turns from n to b, anticlockwise about the tangent: this order faces out
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
            m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
        }
    return m;
}

Mesh cube_fans(int k)
{
    // Integer lattice coordinates keep shared edge points bit-identical on both faces; the
    // scale to the unit cube happens once at the end.
    Mesh m;
    for (int a = 0; a < 3; ++a)
        for (int s = 0; s < 2; ++s) {
            const int b = (a + 1) % 3, e = (a + 2) % 3;
            auto at = [&](int u, int v) {
                glm::dvec3 p(0);
                p[a] = s * k, p[b] = u, p[e] = v;
                m.positions.push_back(p);
                return uint32_t(m.positions.size() - 1);
            };
            std::vector<uint32_t> loop;
            for (int u = 0; u < k; ++u) loop.push_back(at(u, 0));
            for (int v = 0; v < k; ++v) loop.push_back(at(k, v));
            for (int u = k; u > 0; --u) loop.push_back(at(u, k));
            for (int v = k; v > 0; --v) loop.push_back(at(0, v));
            glm::dvec3 c(0);
            c[a] = s * k, c[b] = 0.5 * k, c[e] = 0.5 * k;
            m.positions.push_back(c);
            const uint32_t ci = uint32_t(m.positions.size() - 1);
            for (size_t i = 0; i < loop.size(); ++i) {
                const uint32_t p = loop[i], q = loop[(i + 1) % loop.size()];
                if (s) m.triangles.push_back({ci, p, q});
                else m.triangles.push_back({ci, q, p});
            }
        }
    weld_exact(m);
    for (auto& p : m.positions) p /= double(k);
    return m;
}

Mesh cube_nonuniform()
{
    const std::vector<double> g = {0, 0.001, 0.004, 0.02, 0.5, 0.93, 1};
    return grid_solid(g, g, g, std::vector<char>(6 * 6 * 6, 1));
}

std::vector<std::string> names()
{
    return {"cube", "box-with-hole", "l-block", "staircase", "slot", "slot-narrow", "two-cubes", "box-with-cavity",
            "cylinder", "icosphere", "torus", "washer", "cube-fans", "cube-nonuniform", "torus-knot", "golf-ball"};
}

Mesh by_name(const std::string& name)
{
    // Slot widths and the gap are in units of the unit-size shapes; with d = 0.1 the slot of
    // width 0.2 is exactly 2d (paper Fig. 6).
    if (name == "cube") return cube();
    if (name == "box-with-hole") return box_with_hole();
    if (name == "l-block") return l_block();
    if (name == "staircase") return staircase();
    if (name == "slot") return slot_block(0.2);
    if (name == "slot-narrow") return slot_block(0.19);
    if (name == "two-cubes") return two_cubes(0.15);
    if (name == "box-with-cavity") return box_with_cavity();
    if (name == "cylinder") return cylinder();
    if (name == "icosphere") return icosphere();
    if (name == "torus") return torus();
    if (name == "washer") return washer();
    if (name == "cube-fans") return cube_fans();
    if (name == "cube-nonuniform") return cube_nonuniform();
    if (name == "torus-knot") return torus_knot();
    if (name == "golf-ball") return golf_ball();
    throw InputError(ExitCode::usage, "unknown shape '" + name + "'");
}

} // namespace meshoffset::shapes
