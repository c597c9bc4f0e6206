"""The Python module against closed-form answers and against the CLI's own messages."""
import math
import os
import subprocess
import threading

import numpy as np
import pytest

import meshoffset

QUADS = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


def unit_cube():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    f = np.array([t for q in QUADS for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))])
    return v, f


def volume_and_area(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1).sum() / 2
    return volume, area


def test_cube_offset_has_the_steiner_volume():
    v, f = unit_cube()
    d, t = 0.1, 2e-3
    v2, f2, stats = meshoffset.offset(v, f, distance=d, tolerance=t)
    assert v2.shape[1] == 3 and f2.shape[1] == 3 and len(f2) > 1000
    assert stats["check_passed"] and stats["check_deviation"] <= t
    steiner = 1 + 6 * d + 3 * math.pi * d**2 + 4 / 3 * math.pi * d**3
    volume, area = volume_and_area(v2, f2)
    # Every point of the surface within t of the true one: the volumes differ by at most area * t.
    assert abs(volume - steiner) <= area * t, (volume, steiner)


def test_relative_distance_and_inward_offset():
    v, f = unit_cube()
    diagonal = math.sqrt(3)
    _, _, stats = meshoffset.offset(v, f, distance=-0.05, relative=True, tolerance=2e-3)
    assert stats["distance"] == pytest.approx(-0.05 * diagonal)
    assert stats["tolerance"] == pytest.approx(2e-3 * diagonal)


def sheet():
    """An open square of two triangles: no inside."""
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    return v, np.array([[0, 1, 2], [0, 2, 3]])


def test_an_open_sheet_raises_the_clis_message(tmp_path):
    v, f = sheet()
    with pytest.raises(meshoffset.Error) as e:
        meshoffset.offset(v, f, distance=0.1)
    assert e.value.kind == "input_topology" and e.value.exit_code == 6
    assert "thicken" in str(e.value)
    # The CLI says the same about the same sheet (after its file name).
    meshoffset.save(str(tmp_path / "sheet.off"), v, f)
    cli = subprocess.run([os.environ["MESHOFFSET_CLI"], "offset", str(tmp_path / "sheet.off"), str(tmp_path / "o.ply"),
                          "-d", "0.1"], capture_output=True, text=True)
    assert cli.returncode == 6
    assert str(e.value) in cli.stderr, cli.stderr
    # And thicken takes it.
    v2, f2, stats = meshoffset.thicken(v, f, distance=0.05, tolerance=2e-3)
    assert stats["check_passed"] and len(f2) > 100


def test_bad_arguments_raise_with_their_kind():
    v, f = unit_cube()
    with pytest.raises(meshoffset.Error) as e:
        meshoffset.offset(v, f, distance=0.0)
    assert e.value.kind == "bad_distance" and e.value.exit_code == 7
    with pytest.raises(meshoffset.Error) as e:
        meshoffset.offset(v, np.array([[0, 1, 99]]), distance=0.1)
    assert e.value.kind == "input_corrupt" and "vertex 99" in str(e.value)
    with pytest.raises(meshoffset.Error):
        meshoffset.offset(v[:, :2], f, distance=0.1)


def test_progress_is_reported_and_the_gil_is_released():
    v, f = unit_cube()
    stages, ticks, done = [], [0], threading.Event()

    def tick():
        while not done.is_set():
            ticks[0] += 1
            done.wait(0.001)

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        meshoffset.offset(v, f, distance=0.1, tolerance=1e-3, progress=stages.append)
    finally:
        done.set()
        ticker.join()
    assert "offset sheets" in stages and len(stages) >= 5, stages
    assert ticks[0] > 10, "the other thread did not run while C++ worked"


def test_save_load_evaluate_info_and_hollow(tmp_path):
    v, f = unit_cube()
    v2, f2, _ = meshoffset.offset(v, f, distance=0.1, tolerance=2e-3, seed=3)
    path = str(tmp_path / "o.ply")
    meshoffset.save(path, v2, f2)
    v3, f3 = meshoffset.load(path)
    assert len(f3) == len(f2) and np.abs(v3[f3] - v2[f2]).max() < 1e-5  # renumbered, same triangles
    e = meshoffset.evaluate(v, f, v2, f2, distance=0.1, tolerance=2e-3)
    assert e["hausdorff"] <= 2e-3 and e["self_intersections"] == 0 and e["boundary_edges"] == 0
    i = meshoffset.info(v, f)
    assert i["closed_manifold"] and i["read_as"] == "a clean closed 2-manifold" and i["faces"] == 12
    vh, fh, _ = meshoffset.hollow(v, f, wall=0.1, tolerance=2e-3)
    wall = 1 - 0.8**3
    assert volume_and_area(vh, fh)[0] == pytest.approx(wall, abs=0.02)


def test_same_seed_same_output():
    v, f = unit_cube()
    a = meshoffset.offset(v, f, distance=0.1, tolerance=3e-3, seed=5, threads=1)
    b = meshoffset.offset(v, f, distance=0.1, tolerance=3e-3, seed=5, threads=2)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_offsets_a_trimesh():
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=(1, 1, 1))
    v2, f2, _ = meshoffset.offset(box.vertices, box.faces, distance=0.02, relative=True)
    out = trimesh.Trimesh(v2, f2)
    assert out.is_watertight and out.volume > box.volume
