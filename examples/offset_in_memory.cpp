// Offset a unit cube held in memory by 0.1 and compare its volume with the Steiner formula.
// Built and run by the tests against the installed package (tests/install_test.sh).
#include <cmath>
#include <cstdio>

#include <meshoffset/meshoffset.h>

int main()
{
    meshoffset::TriangleMesh cube;
    cube.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    cube.triangles = {{0, 3, 2}, {0, 2, 1}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                      {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    try {
        const double d = 0.1, t = 2e-3;
        const meshoffset::Result r = meshoffset::offset(cube, {.distance = d, .tolerance = t});
        double volume = 0;
        for (const auto& f : r.mesh.triangles) {
            const auto &a = r.mesh.vertices[f[0]], &b = r.mesh.vertices[f[1]], &c = r.mesh.vertices[f[2]];
            volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                       a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
        }
        const double steiner = 1 + 6 * d + 3 * M_PI * d * d + 4.0 / 3 * M_PI * d * d * d;
        std::printf("meshoffset %s: %zu triangles, volume %.5f (Steiner %.5f), checked within %.2f t\n",
                    meshoffset::version(), r.mesh.triangles.size(), volume, steiner, r.stats.deviation / t);
        return r.stats.check_passed && std::abs(volume - steiner) < 0.02 ? 0 : 1;
    } catch (const meshoffset::InputError& e) {
        std::fprintf(stderr, "offset_in_memory: %s\n", e.what());
        return int(e.code());
    }
}
