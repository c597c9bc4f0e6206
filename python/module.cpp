// Python bindings of the public API (include/meshoffset/meshoffset.h): numpy arrays in and out,
// the GIL released while C++ runs, InputError raised as meshoffset.Error with the CLI's message.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "meshoffset/meshoffset.h"

namespace py = pybind11;
using namespace meshoffset;

namespace {

using Vertices = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Faces = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;

TriangleMesh from_numpy(const Vertices& v, const Faces& f)
{
    if (v.ndim() != 2 || v.shape(1) != 3) throw InputError(ExitCode::input_corrupt, "vertices must be an (n, 3) array");
    if (f.ndim() != 2 || f.shape(1) != 3) throw InputError(ExitCode::input_corrupt, "faces must be an (m, 3) array");
    TriangleMesh m;
    m.vertices.resize(size_t(v.shape(0)));
    std::memcpy(m.vertices.data(), v.data(), m.vertices.size() * sizeof(m.vertices[0]));
    m.triangles.resize(size_t(f.shape(0)));
    const int64_t* idx = f.data();
    for (size_t i = 0; i < m.triangles.size() * 3; ++i) {
        if (idx[i] < 0 || idx[i] >= int64_t(m.vertices.size()))
            throw InputError(ExitCode::input_corrupt, "face " + std::to_string(i / 3) + " refers to vertex " +
                                                          std::to_string(idx[i]) + ", the mesh has " +
                                                          std::to_string(m.vertices.size()) + " vertices");
        m.triangles[i / 3][i % 3] = uint32_t(idx[i]);
    }
    return m;
}

//! A vector handed to numpy without a copy: the array owns it through a capsule.
template <typename T, size_t N> py::array owned_array(std::vector<std::array<T, N>>&& v)
{
    auto* heap = new std::vector<std::array<T, N>>(std::move(v));
    py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<std::array<T, N>>*>(p); });
    return py::array_t<T>({py::ssize_t(heap->size()), py::ssize_t(N)}, reinterpret_cast<const T*>(heap->data()), owner);
}

py::tuple to_numpy(TriangleMesh&& m)
{
    py::array v = owned_array(std::move(m.vertices));
    py::array f = owned_array(std::move(m.triangles));
    return py::make_tuple(v, f);
}

py::object parse_json(const std::string& s) { return py::module_::import("json").attr("loads")(s); }

Settings settings(double distance, bool relative, double tolerance, uint64_t seed, int threads, bool check, bool strict,
                  bool keep_defective, bool force, const std::function<void(const std::string&)>& progress)
{
    Settings s{.distance = distance, .tolerance = tolerance, .relative = relative, .force = force, .seed = seed,
               .threads = threads, .check = check, .strict = strict, .keep_defective = keep_defective};
    if (progress)
        s.progress = [progress](const std::string& stage) {
            py::gil_scoped_acquire gil; // the pipeline runs without the GIL
            progress(stage);
        };
    return s;
}

//! (vertices, faces, stats) with the warnings in stats["warnings"].
py::tuple to_python(Result&& r)
{
    py::object stats = parse_json(r.stats.json);
    stats["warnings"] = py::cast(r.warnings);
    py::tuple mesh = to_numpy(std::move(r.mesh));
    return py::make_tuple(mesh[0], mesh[1], stats);
}

const char* kind_name(ExitCode c)
{
    switch (c) {
    case ExitCode::usage: return "usage";
    case ExitCode::input_missing: return "input_missing";
    case ExitCode::input_corrupt: return "input_corrupt";
    case ExitCode::input_nonfinite: return "input_nonfinite";
    case ExitCode::input_topology: return "input_topology";
    case ExitCode::bad_distance: return "bad_distance";
    case ExitCode::output_path: return "output_path";
    case ExitCode::defective_result: return "defective_result";
    default: return "internal";
    }
}

using Progress = std::function<void(const std::string&)>;

//! offset and thicken: the same arguments, the same result.
auto offset_like(Result (*call)(const TriangleMesh&, const Settings&))
{
    return [call](const Vertices& v, const Faces& f, double distance, bool relative, double tolerance, uint64_t seed,
                  int threads, bool check, bool strict, bool keep_defective, bool force, const Progress& progress) {
        const TriangleMesh in = from_numpy(v, f);
        const Settings s = settings(distance, relative, tolerance, seed, threads, check, strict, keep_defective, force, progress);
        Result r;
        {
            py::gil_scoped_release nogil;
            r = call(in, s);
        }
        return to_python(std::move(r));
    };
}

#define MESHOFFSET_SETTINGS_ARGS                                                                                       \
    py::arg("relative") = false, py::arg("tolerance") = 0.0, py::arg("seed") = 1, py::arg("threads") = 0,              \
        py::arg("check") = true, py::arg("strict") = false, py::arg("keep_defective") = false, py::arg("force") = false, \
        py::arg("progress") = nullptr

} // namespace

PYBIND11_MODULE(meshoffset, m)
{
    m.doc() = "Offsets of triangle meshes: outward, inward, hollow and thickened, accurate to a tolerance, "
              "with sharp concave creases. Arrays: vertices (n, 3) float64, faces (m, 3) integer.";
    static py::exception<InputError> error(m, "Error", PyExc_ValueError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const InputError& e) {
            py::object instance = py::handle(error.ptr())(e.what()); // an instance of meshoffset.Error
            instance.attr("kind") = kind_name(e.code());
            instance.attr("exit_code") = int(e.code());
            PyErr_SetObject(error.ptr(), instance.ptr());
        }
    });

    m.def("offset", offset_like(&meshoffset::offset), py::arg("vertices"), py::arg("faces"), py::arg("distance"),
          MESHOFFSET_SETTINGS_ARGS,
          "Offset by distance (> 0 outward, < 0 inward); relative: distance and tolerance are fractions of the "
          "bbox diagonal. Returns (vertices, faces, stats).");
    m.def("thicken", offset_like(&meshoffset::thicken), py::arg("vertices"), py::arg("faces"), py::arg("distance"),
          MESHOFFSET_SETTINGS_ARGS, "Thicken an open sheet by distance on both sides. Returns (vertices, faces, stats).");
    m.def(
        "hollow",
        [](const Vertices& v, const Faces& f, double wall, double distance, bool relative, double tolerance, uint64_t seed,
           int threads, bool check, bool strict, bool keep_defective, bool force, const Progress& progress) {
            const TriangleMesh in = from_numpy(v, f);
            const Settings s = settings(distance, relative, tolerance, seed, threads, check, strict, keep_defective, force, progress);
            Result r;
            {
                py::gil_scoped_release nogil;
                r = hollow(in, wall, s);
            }
            return to_python(std::move(r));
        },
        py::arg("vertices"), py::arg("faces"), py::arg("wall"), py::arg("distance") = 0.0, MESHOFFSET_SETTINGS_ARGS,
        "Hollow to a wall of thickness wall (after an outward offset by distance, if not 0). Returns (vertices, faces, stats).");
    m.def(
        "evaluate",
        [](const Vertices& v, const Faces& f, const Vertices& v2, const Faces& f2, double distance, bool relative,
           double tolerance, int threads) {
            const TriangleMesh in = from_numpy(v, f), out = from_numpy(v2, f2);
            Evaluation e;
            {
                py::gil_scoped_release nogil;
                e = evaluate(in, out, {.distance = distance, .tolerance = tolerance, .relative = relative, .threads = threads});
            }
            return parse_json(e.json);
        },
        py::arg("vertices"), py::arg("faces"), py::arg("offset_vertices"), py::arg("offset_faces"), py::arg("distance"),
        py::arg("relative") = false, py::arg("tolerance") = 0.0, py::arg("threads") = 0,
        "How far an offset is from the true offset by distance (dense sampling): a dict with hausdorff, crease_error, ...");
    m.def(
        "info",
        [](const Vertices& v, const Faces& f) {
            const TriangleMesh in = from_numpy(v, f);
            MeshInfo i;
            {
                py::gil_scoped_release nogil;
                i = info(in);
            }
            return parse_json(i.json);
        },
        py::arg("vertices"), py::arg("faces"), "What a mesh is and how offset will read it, as a dict.");
    m.def(
        "load",
        [](const std::string& path) {
            TriangleMesh mesh;
            {
                py::gil_scoped_release nogil;
                mesh = load(path);
            }
            return to_numpy(std::move(mesh));
        },
        py::arg("path"), "Read STL, OBJ, PLY or OFF: (vertices, faces).");
    m.def(
        "save",
        [](const std::string& path, const Vertices& v, const Faces& f) {
            const TriangleMesh mesh = from_numpy(v, f);
            py::gil_scoped_release nogil;
            save(mesh, path);
        },
        py::arg("path"), py::arg("vertices"), py::arg("faces"), "Write by the extension (.stl .obj .ply .off), atomically.");
    m.attr("__version__") = version();
}
