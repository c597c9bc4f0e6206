#!/usr/bin/env python3
"""meshoffset against the volumetric baseline (OpenVDB), side by side in one run, and a scaling
study. Writes bench/results/vdb-compare.json (raw) and docs/benchmarks.md (tables).

    bash scripts/install-bench-deps.sh            # OpenVDB, gnuplot-free: plots are PNGs we draw
    python3 bench/vdb_compare.py [--models M ...] [--distances 1 2 5] [--quick]

Every output is measured by `meshoffset eval`: two-sided Hausdorff and crease error relative to
the bbox diagonal, closed/manifold/self-intersection status. Time and peak RSS come from
/usr/bin/time -v around each command (wall time of the whole process, loading included).
"""
import argparse, datetime, json, math, os, re, shutil, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MESHOFFSET = os.environ.get("MESHOFFSET_BIN", os.path.join(ROOT, "build-bench/tools/meshoffset"))
VDB = os.environ.get("VDB_OFFSET_BIN", os.path.join(ROOT, "build-bench/bench/vdb_offset"))
VOXELS = [200, 400, 800]  # baseline voxel = diagonal / k (d/4, d/8, d/16 at d = 2%)


def timed(cmd):
    """Runs cmd under /usr/bin/time -v; returns (stdout, seconds, peak RSS in MB)."""
    r = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip().splitlines()[-1:]}")
    wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", r.stderr)
    h, m, s = wall.groups()
    seconds = (int(h) if h else 0) * 3600 + int(m) * 60 + float(s)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr).group(1)) / 1024
    return r.stdout, seconds, rss


def info(path):
    return json.loads(subprocess.run([MESHOFFSET, "info", "--json", path], capture_output=True, text=True).stdout)


def evaluate(model, out, d_pct):
    r = subprocess.run([MESHOFFSET, "eval", model, out, "-d", f"{d_pct}%", "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"eval {out}: {r.stderr.strip()}")
    return json.loads(r.stdout)


def ours(model, d_pct, tmp, threads=2):
    out = os.path.join(tmp, "ours.ply")
    stats = os.path.join(tmp, "ours.json")
    _, sec, rss = timed([MESHOFFSET, "offset", model, out, "-d", f"{d_pct}%", "--threads", str(threads),
                         "--stats", stats, "--quiet"])
    st = json.load(open(stats))
    return {"seconds": sec, "rss_mb": rss, "stages": {s["name"]: s["seconds"] for s in st["stages"]}}, out


def baseline(model, d, diag, k, tmp):
    out = os.path.join(tmp, f"vdb{k}.ply")
    stdout, sec, rss = timed([VDB, model, out, repr(d), repr(diag / k)])
    return {"voxel_of_diag": k, "seconds": sec, "rss_mb": rss, **json.loads(stdout)}, out


def loglog(x0, y0, x1, y1, x):
    """y at x on the straight line through (x0, y0), (x1, y1) in log-log."""
    t = (math.log(x) - math.log(x0)) / (math.log(x1) - math.log(x0))
    return math.exp(math.log(y0) + t * (math.log(y1) - math.log(y0)))


def matched(base_runs, target):
    """Baseline time, memory and faces where its Hausdorff equals `target`, interpolated in
    log-log between the two voxel sizes around it (extrapolated from the two finest if none)."""
    runs = sorted(base_runs, key=lambda r: -r["eval"]["hausdorff_rel"])  # coarse first
    pair, note = None, "interpolated"
    for a, b in zip(runs, runs[1:]):
        if a["eval"]["hausdorff_rel"] >= target >= b["eval"]["hausdorff_rel"]:
            pair = (a, b)
    if pair is None:
        if target > runs[0]["eval"]["hausdorff_rel"]:
            pair, note = (runs[0], runs[1]), "extrapolated (coarser than diag/200)"
        else:
            pair, note = (runs[-2], runs[-1]), "extrapolated (finer than the finest voxel run)"
    a, b = pair
    ha, hb = a["eval"]["hausdorff_rel"], b["eval"]["hausdorff_rel"]
    if ha == hb:
        return {"seconds": b["seconds"], "rss_mb": b["rss_mb"], "triangles": b["triangles"],
                "crease_rel": b["eval"]["crease_error_rel"], "note": "flat"}
    f = lambda key: loglog(ha, a[key], hb, b[key], target)
    fe = lambda key: loglog(ha, max(a["eval"][key], 1e-12), hb, max(b["eval"][key], 1e-12), target)
    return {"seconds": f("seconds"), "rss_mb": f("rss_mb"), "triangles": f("triangles"),
            "crease_rel": fe("crease_error_rel"), "note": note}


def write_off_scaled_or_subdivided(src, dst, scale=1.0, subdivide=0):
    """OFF copy of a triangle mesh, scaled about the origin, after `subdivide` 1-to-4 splits."""
    tokens = [t for line in open(src) for t in line.split("#")[0].split()]
    assert tokens[0] == "OFF"
    nv, nf = int(tokens[1]), int(tokens[2])
    pos = [tuple(float(x) * scale for x in tokens[4 + 3 * i: 7 + 3 * i]) for i in range(nv)]
    at = 4 + 3 * nv
    faces = []
    for _ in range(nf):
        n = int(tokens[at])
        faces.append(tuple(int(x) for x in tokens[at + 1: at + 1 + n]))
        at += 1 + n
    for _ in range(subdivide):
        mid = {}

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                mid[key] = len(pos)
                pos.append(tuple((pos[a][i] + pos[b][i]) / 2 for i in range(3)))
            return mid[key]
        nfaces = []
        for a, b, c in faces:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nfaces += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        faces = nfaces
    with open(dst, "w") as f:
        f.write(f"OFF\n{len(pos)} {len(faces)} 0\n")
        f.writelines(f"{x!r} {y!r} {z!r}\n" for x, y, z in pos)
        f.writelines(f"3 {a} {b} {c}\n" for a, b, c in faces)


def scaling(model, tmp):
    """The paper's Fig. 7: fixed absolute d and t, the part scaled (size) or subdivided (faces)."""
    diag = info(model)["diagonal"]
    d, t = 0.02 * diag, 1e-3 * diag
    rows = []
    for kind, values in (("size", [1, 2, 4]), ("faces", [0, 1, 2, 3])):
        for v in values:
            path = os.path.join(tmp, f"scaled-{kind}-{v}.off")
            write_off_scaled_or_subdivided(model, path, scale=v if kind == "size" else 1.0,
                                           subdivide=v if kind == "faces" else 0)
            faces = info(path)["faces"]
            for threads in (1, 2):
                out = os.path.join(tmp, "scaled.ply")
                _, sec, rss = timed([MESHOFFSET, "offset", path, out, "-d", repr(d), "-t", repr(t),
                                     "--threads", str(threads), "--quiet"])
                rows.append({"kind": kind, "value": v, "faces": faces, "threads": threads, "seconds": sec,
                             "rss_mb": rss})
                print(f"  scaling {kind}={v} faces={faces} threads={threads}: {sec:.2f} s {rss:.0f} MB", flush=True)
    return rows


def fit(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="*", default=None)
    ap.add_argument("--distances", nargs="*", type=float, default=[1, 2, 5])
    ap.add_argument("--no-scaling", action="store_true")
    ap.add_argument("--page-only", action="store_true", help="rewrite docs/benchmarks.md from the recorded JSON")
    ap.add_argument("--out", default=None,
                    help="write bench/results/OUT.json and bench/results/OUT.md instead of vdb-compare.json and "
                         "docs/benchmarks.md (a partial run beside the full one), no images")
    args = ap.parse_args()
    json_path = os.path.join(ROOT, "bench/results", (args.out or "vdb-compare") + ".json")
    page_path = os.path.join(ROOT, "bench/results", args.out + ".md") if args.out else os.path.join(ROOT, "docs/benchmarks.md")
    if args.page_only:
        write_page(json.load(open(json_path)), page_path)
        return
    models = args.models or [os.path.join(ROOT, "samples/part.off")] + sorted(
        os.path.join(ROOT, "../shared/models", f) for f in os.listdir(os.path.join(ROOT, "../shared/models"))
        if f.endswith((".off", ".obj")))
    for exe in (MESHOFFSET, VDB):
        if not os.access(exe, os.X_OK):
            sys.exit(f"{exe} missing: build with scripts/build-bench.sh")
    tmp = tempfile.mkdtemp(prefix="meshoffset-bench-")
    results = {"date": datetime.date.today().isoformat(), "cores": os.cpu_count(),
               "cpu": next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?"),
               "cases": [], "scaling": []}
    for model in models:
        # Defective inputs (several shells, non-manifold, cracks) are offset too: meshoffset
        # repairs them; a part it refuses is listed as refused.
        name = os.path.basename(model)
        diag = info(model)["diagonal"]
        for d_pct in args.distances:
            d = d_pct / 100 * diag
            case = {"model": name, "d_pct": d_pct}
            try:
                o, out = ours(model, d_pct, tmp)
            except RuntimeError as e:
                print(f"{name} d={d_pct}%: meshoffset refused it: {e}", flush=True)
                results.setdefault("refused", []).append({"model": name, "d_pct": d_pct, "error": str(e)})
                continue
            o["eval"] = evaluate(model, out, d_pct)
            o["triangles"] = o["eval"].get("output_faces") or int(info(out)["faces"])
            case["ours"] = o
            if model == models[0] and d_pct == 2:
                shutil.copy(out, os.path.join(tmp, "show-ours.ply"))
            case["baseline"] = []
            for k in VOXELS:
                b, bout = baseline(model, d, diag, k, tmp)
                b["eval"] = evaluate(model, bout, d_pct)
                case["baseline"].append(b)
                if model == models[0] and d_pct == 2 and k == 400:
                    shutil.copy(bout, os.path.join(tmp, "show-vdb.ply"))
            case["matched"] = matched(case["baseline"], o["eval"]["hausdorff_rel"])
            results["cases"].append(case)
            m = case["matched"]
            print(f"{name} d={d_pct}%: ours {o['seconds']:.2f} s {o['rss_mb']:.0f} MB H={o['eval']['hausdorff_rel']:.2e} "
                  f"crease={o['eval']['crease_error_rel']:.2e}; baseline at matched H: {m['seconds']:.2f} s "
                  f"{m['rss_mb']:.0f} MB crease={m['crease_rel']:.2e} ({m['note']})", flush=True)
    if not args.no_scaling:
        results["scaling"] = scaling(models[0], tmp)
    os.makedirs(os.path.join(ROOT, "bench/results"), exist_ok=True)
    json.dump(results, open(json_path, "w"), indent=1)
    if not args.out:
        render_images(models[0], tmp)
    write_page(results, page_path)


def render_images(model, tmp):
    img = os.path.join(ROOT, "docs/images")
    os.makedirs(img, exist_ok=True)
    for tag in ("ours", "vdb"):
        src = os.path.join(tmp, f"show-{tag}.ply")
        if os.path.exists(src):
            subprocess.run([MESHOFFSET, "render", src, os.path.join(img, f"bench-{tag}-error.png"), "--error-map",
                            "--reference", model, "--distance", "2%", "--size", "800x600", "--scale", "0.2%"],
                           check=True)


def write_page(r, path):
    L = ["# Benchmarks: meshoffset against OpenVDB", "",
         f"Recorded {r['date']} on {r['cores']} cores ({r['cpu']}), shared with other work: absolute times are",
         "upper bounds, the ratios come from runs side by side in one session. Regenerate with",
         "`bash scripts/install-bench-deps.sh && bash scripts/build-bench.sh && python3 bench/vdb_compare.py`",
         "(raw numbers: `bench/results/vdb-compare.json`).", "",
         "Baseline: `openvdb::tools::meshToVolume` (exterior band d/voxel + 3, interior 3) and `volumeToMesh` at",
         "isovalue d, adaptivity 0, quads split (`bench/vdb_offset.cpp`), at voxel 1/200, 1/400 and 1/800 of the",
         "diagonal (d/4, d/8, d/16 at d = 2%). meshoffset:",
         "default tolerance (1e-3 of the diagonal), 2 threads, no prefilter. Hausdorff (two-sided, to the true",
         "offset) and crease error are relative to the bbox diagonal, all from `meshoffset eval`.", "",
         "## Side by side", "",
         "| model | d | tool | time s | peak MB | faces | Hausdorff | crease err | closed, manifold, no self-int. |",
         "|---|---|---|---|---|---|---|---|---|"]
    def status(e):
        ok = e["boundary_edges"] == 0 and e["nonmanifold_edges"] == 0 and e["nonmanifold_vertices"] == 0
        return ("yes" if ok else "NO") + (", 0" if e["self_intersections"] == 0 else f", {e['self_intersections']} pairs")
    for c in r["cases"]:
        o = c["ours"]
        L.append(f"| {c['model']} | {c['d_pct']:g}% | meshoffset | {o['seconds']:.2f} | {o['rss_mb']:.0f} | {o['triangles']} | "
                 f"{o['eval']['hausdorff_rel']:.2e} | {o['eval']['crease_error_rel']:.2e} | {status(o['eval'])} |")
        for b in c["baseline"]:
            L.append(f"| | | OpenVDB diag/{b['voxel_of_diag']} | {b['seconds']:.2f} | {b['rss_mb']:.0f} | {b['triangles']} | "
                     f"{b['eval']['hausdorff_rel']:.2e} | {b['eval']['crease_error_rel']:.2e} | {status(b['eval'])} |")
    L += ["", "## At matched accuracy", "",
          "The baseline's time, memory, faces and crease error where its Hausdorff equals ours (log-log",
          "interpolation between its voxel runs). Ratios > 1 favour meshoffset.", "",
          "| model | d | our Hausdorff | time ratio | memory ratio | faces ratio | crease ratio | how |",
          "|---|---|---|---|---|---|---|---|"]
    for c in r["cases"]:
        o, m = c["ours"], c["matched"]
        cr = m["crease_rel"] / max(o["eval"]["crease_error_rel"], 1e-12)
        L.append(f"| {c['model']} | {c['d_pct']:g}% | {o['eval']['hausdorff_rel']:.2e} | {m['seconds'] / o['seconds']:.2f} | "
                 f"{m['rss_mb'] / o['rss_mb']:.2f} | {m['triangles'] / o['triangles']:.1f} | {cr:.1f} | {m['note']} |")
    L += ["", "## Against the targets", "", "Cases meeting each target of the benchmark issue (at matched Hausdorff):", ""]
    cases = r["cases"]
    def count(pred):
        return f"{sum(1 for c in cases if pred(c))} of {len(cases)}"
    o_ = lambda c: c["ours"]
    L.append("- closed, manifold, no self-intersections (ours): " + count(
        lambda c: o_(c)["eval"]["boundary_edges"] == 0 and o_(c)["eval"]["nonmanifold_edges"] == 0
        and o_(c)["eval"]["self_intersections"] == 0))
    L.append("- crease error at least 5x smaller: " + count(
        lambda c: c["matched"]["crease_rel"] >= 5 * max(o_(c)["eval"]["crease_error_rel"], 1e-12)))
    L.append("- at least 5x faster: " + count(lambda c: c["matched"]["seconds"] >= 5 * o_(c)["seconds"]))
    L.append("- at most a fifth of the peak memory: " + count(lambda c: c["matched"]["rss_mb"] >= 5 * o_(c)["rss_mb"]))
    L.append("- at most a tenth of the faces: " + count(lambda c: c["matched"]["triangles"] >= 10 * o_(c)["triangles"]))
    L.append("- no slower and no more peak memory than the baseline: " + count(
        lambda c: c["matched"]["seconds"] >= o_(c)["seconds"] and c["matched"]["rss_mb"] >= o_(c)["rss_mb"]))
    for x in r.get("refused", []):
        L.append(f"- refused by meshoffset: {x['model']} at {x['d_pct']:g}%: {x['error']}")
    if r["scaling"]:
        L += ["", "## Scaling (the paper's Fig. 7)", "",
              "The bundled part at fixed absolute d (2% of its diagonal) and t (1e-3 of it): scaled up (size) with",
              "the same faces, and subdivided 1-to-4 (faces) at the same size.", "",
              "| kind | factor | faces | threads | time s | peak MB |", "|---|---|---|---|---|---|"]
        for s in r["scaling"]:
            L.append(f"| {s['kind']} | {s['value']} | {s['faces']} | {s['threads']} | {s['seconds']:.2f} | {s['rss_mb']:.0f} |")
        L.append("")
        for kind, xkey, label in (("size", "value", "scale factor"), ("faces", "faces", "face count")):
            for th in (1, 2):
                rows = [s for s in r["scaling"] if s["kind"] == kind and s["threads"] == th]
                if len(rows) > 1:
                    L.append(f"- {kind}, {th} thread(s): time ~ {label}^{fit([s[xkey] for s in rows], [s['seconds'] for s in rows]):.2f}, "
                             f"memory ~ {label}^{fit([s[xkey] for s in rows], [s['rss_mb'] for s in rows]):.2f}")
        one = {(s["kind"], s["value"]): s["seconds"] for s in r["scaling"] if s["threads"] == 1}
        two = {(s["kind"], s["value"]): s["seconds"] for s in r["scaling"] if s["threads"] == 2}
        L.append("- 2-thread speed-up: " + ", ".join(f"{k[0]} {k[1]}: {one[k] / two[k]:.2f}x" for k in one if k in two))
    if not path.endswith("docs/benchmarks.md"):
        open(path, "w").write("\n".join(L) + "\n")
        return
    L += ["", "## Pictures", "",
          "Distance error per face of the bundled part at d = 2%, one colour scale for both (blue 0, red",
          "2e-3 of the diagonal): meshoffset,",
          "then OpenVDB at voxel d/8 (1/400 of the diagonal). The map colours each face by its centre's",
          "distance error, so the baseline's rounded creases show only as thin strips along them; its",
          "Hausdorff comes from the true crease lying far from its surface.", "",
          "![meshoffset](images/bench-ours-error.png)", "![OpenVDB at d/8](images/bench-vdb-error.png)", ""]
    open(path, "w").write("\n".join(L))


if __name__ == "__main__":
    main()
