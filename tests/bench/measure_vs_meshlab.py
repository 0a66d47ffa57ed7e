#!/usr/bin/env python3
"""measure_vs_meshlab: `talkinghead measure` against MeshLab's own Hausdorff filter (issue 3).

Not a test: a bench run by hand. It needs MeshLab 2020.09's `meshlabserver` (Debian 12:
`apt-get install meshlab`, the last release that ships it) and `xvfb-run` (MeshLab's Qt needs a
display even without a window).

    measure_vs_meshlab.py --talkinghead build/app/talkinghead A.obj B.obj [A2.obj B2.obj ...]
    measure_vs_meshlab.py --talkinghead build/app/talkinghead --fits DIR [--methods refined]
        (DIR: a bench_fit_heads --out folder; every DIR/<head>/<method>/ with mesh.obj and
        report.json is measured against the input its report names; MeshLab's maxima and means
        are then also given as % of the head height the report used)
    --samplings default,1M   only these of the four samplings below

For every pair and both directions it runs four samplings, each in both tools with the same
settings (MeshLab: SampleVert/SampleEdge/SampleFace, SampleNum, MaxDist far beyond the meshes so
nothing is capped):
  vertices          every vertex: deterministic, so the two must agree to float precision
                    (MeshLab computes in single precision);
  vertices+edges    plus SampleNum points evenly along the edges by length: deterministic
                    up to where each tool starts its spacing;
  default           plus SampleNum Monte-Carlo points on the faces by area, SampleNum = the
                    sampled mesh's vertex count (MeshLab's default): the two random samplings
                    differ, so max and mean differ by the sampling noise;
  1M                the same with SampleNum = 1,000,000, where that noise is small.
It prints max and mean of each, their relative differences, and a summary. For the noise floor
of the default sampling it also runs MeshLab against itself: the same two surfaces with their
faces listed in reverse order, so its random face samples fall elsewhere.

The OBJ files are converted to binary PLY for MeshLab the way talkinghead reads them
(positions as written, polygons split as fans, faces with a repeated corner dropped): MeshLab
2020.09's OBJ importer asserts on files with texture coordinates.
"""
import argparse
import json
import os
import re
import struct
import subprocess
import sys
import tempfile

SAMPLINGS = [
    # name, vertices, edges, faces, samples (0: the sampled mesh's vertex count)
    ("vertices", True, False, False, 0),
    ("vertices+edges", True, True, False, 0),
    ("default", True, True, True, 0),
    ("1M", True, True, True, 1000000),
]


def read_obj(path):
    positions, faces = [], []
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("v "):
                x, y, z = line.split()[1:4]
                positions.append((float(x), float(y), float(z)))
            elif line.startswith("f "):
                idx = []
                for tok in line.split()[1:]:
                    i = int(tok.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(positions) + i)
                for k in range(1, len(idx) - 1):
                    a, b, c = idx[0], idx[k], idx[k + 1]
                    if a != b and b != c and a != c:
                        faces.append((a, b, c))
    return positions, faces


def write_ply(path, positions, faces):
    with open(path, "wb") as f:
        f.write(
            (
                "ply\nformat binary_little_endian 1.0\n"
                f"element vertex {len(positions)}\n"
                "property float x\nproperty float y\nproperty float z\n"
                f"element face {len(faces)}\n"
                "property list uchar int vertex_indices\nend_header\n"
            ).encode()
        )
        f.write(b"".join(struct.pack("<3f", *p) for p in positions))
        f.write(b"".join(struct.pack("<B3i", 3, *t) for t in faces))


def used_vertex_count(faces):
    return len({v for t in faces for v in t})


FILTER = """ <filter name="Hausdorff Distance">
  <Param type="RichMesh" value="{sampled}" name="SampledMesh"/>
  <Param type="RichMesh" value="{target}" name="TargetMesh"/>
  <Param type="RichBool" value="false" name="SaveSample"/>
  <Param type="RichBool" value="{v}" name="SampleVert"/>
  <Param type="RichBool" value="{e}" name="SampleEdge"/>
  <Param type="RichBool" value="false" name="SampleFauxEdge"/>
  <Param type="RichBool" value="{f}" name="SampleFace"/>
  <Param type="RichInt" value="{n}" name="SampleNum"/>
  <Param type="RichAbsPerc" value="{cap}" min="0" max="{cap}" name="MaxDist"/>
 </filter>
"""
RESULT = re.compile(
    r"LOG: \d+\s+Sampled (\d+) pts[^\n]*\nLOG: \d+\s+min : ([-0-9.e+]+)\s+max ([-0-9.e+]+)"
    r"\s+mean : ([-0-9.e+]+)\s+RMS : ([-0-9.e+]+)"
)


def meshlab(ply_a, ply_b, counts, sampling, cap):
    """Both directions in one meshlabserver run; counts = (vertices of A, vertices of B)."""
    _, v, e, f, n = sampling
    b = lambda x: "true" if x else "false"
    body = "".join(
        FILTER.format(sampled=s, target=1 - s, v=b(v), e=b(e), f=b(f), n=n or counts[s], cap=cap)
        for s in (0, 1)
    )
    with tempfile.NamedTemporaryFile("w", suffix=".mlx", delete=False) as script:
        script.write("<!DOCTYPE FilterScript>\n<FilterScript>\n" + body + "</FilterScript>\n")
    try:
        out = subprocess.run(
            ["xvfb-run", "-a", "meshlabserver", "-i", ply_a, "-i", ply_b, "-s", script.name],
            capture_output=True, text=True, timeout=600,
        )
    finally:
        os.unlink(script.name)
    text = out.stdout + out.stderr
    # Each result is logged once ("LOG: 2 …", in the order of the filters); the filters' own
    # messages, which meshlabserver prints cumulatively, are not matched.
    found = list(RESULT.finditer(text))
    if len(found) != 2:
        raise RuntimeError("meshlabserver did not give two Hausdorff results:\n" + text[-2000:])
    return [
        {"samples": int(m.group(1)), "max": float(m.group(3)), "mean": float(m.group(4))}
        for m in found
    ]


def ours(binary, obj_a, obj_b, sampling):
    _, v, e, f, n = sampling
    assert v, "talkinghead measure always samples the vertices"
    args = [binary, "measure", "--json", obj_a, obj_b]
    if not e:
        args.append("--no-edges")
    if not f:
        args.append("--no-faces")
    if n:
        args += ["--samples", str(n)]
    r = json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)
    return [
        {"samples": r[k]["samples"], "max": r[k]["max"], "mean": r[k]["mean"]}
        for k in ("a_to_b", "b_to_a")
    ]


def pairs_from_fits(folder, methods):
    out = []
    for head in sorted(os.listdir(folder)):
        for method in methods:
            d = os.path.join(folder, head, method)
            rep = os.path.join(d, "report.json")
            if os.path.isfile(rep):
                with open(rep) as f:
                    r = json.load(f)
                out.append((f"{head}/{method}", os.path.join(d, "mesh.obj"), r["input"],
                            r["quality"]["height"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--talkinghead", required=True)
    ap.add_argument("--fits")
    ap.add_argument("--methods", default="paper,refined")
    ap.add_argument("--samplings", default=",".join(s[0] for s in SAMPLINGS))
    ap.add_argument("meshes", nargs="*")
    a = ap.parse_args()
    wanted = a.samplings.split(",")
    samplings = [s for s in SAMPLINGS if s[0] in wanted]
    if len(samplings) != len(wanted):
        ap.error(f"--samplings: choose from {', '.join(s[0] for s in SAMPLINGS)}")
    pairs = pairs_from_fits(a.fits, a.methods.split(",")) if a.fits else []
    if len(a.meshes) % 2:
        ap.error("meshes come in pairs A B")
    for i in range(0, len(a.meshes), 2):
        pairs.append((os.path.basename(a.meshes[i]), a.meshes[i], a.meshes[i + 1], None))
    if not pairs:
        ap.error("nothing to measure")
    worst = {s[0]: [0.0, 0.0] for s in samplings}
    of_height = []  # (pair, sampling, direction, MeshLab max %, mean %) for fits
    self_noise = [0.0, 0.0]  # MeshLab default vs MeshLab default on the reversed face lists
    failures = []
    print(f"{'pair':34} {'dir':4} {'sampling':15} {'samples':>9} {'MeshLab max':>12} {'ours':>12}"
          f" {'Δmax':>7} {'MeshLab mean':>12} {'ours':>12} {'Δmean':>7}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, obj_a, obj_b, height in pairs:
            meshes = [read_obj(obj_a), read_obj(obj_b)]
            plys = [os.path.join(tmp, "a.ply"), os.path.join(tmp, "b.ply")]
            reversed_plys = [os.path.join(tmp, "a_rev.ply"), os.path.join(tmp, "b_rev.ply")]
            for m, p, r in zip(meshes, plys, reversed_plys):
                write_ply(p, *m)
                write_ply(r, m[0], m[1][::-1])
            counts = [used_vertex_count(m[1]) for m in meshes]
            diag = max(
                max(c) - min(c) for m in meshes for c in zip(*m[0])
            ) * 10  # far beyond any distance between the two: no cap
            for sampling in samplings:
                try:
                    ml = meshlab(*plys, counts, sampling, diag)
                except (RuntimeError, subprocess.TimeoutExpired) as e:
                    # MeshLab 2020.09 aborts on some meshes (an assertion in its face grid).
                    print(f"{name:34} {sampling[0]:15} MeshLab failed: {str(e).strip().splitlines()[-2:]}")
                    failures.append(name)
                    break
                us = ours(a.talkinghead, obj_a, obj_b, sampling)
                if height:
                    for d, m in enumerate(ml):
                        of_height.append((name, sampling[0], "A→B" if d == 0 else "B→A",
                                          100 * m["max"] / height, 100 * m["mean"] / height))
                for d, (m, u) in enumerate(zip(ml, us)):
                    dmax = (u["max"] - m["max"]) / m["max"] if m["max"] else 0.0
                    dmean = (u["mean"] - m["mean"]) / m["mean"] if m["mean"] else 0.0
                    w = worst[sampling[0]]
                    w[0], w[1] = max(w[0], abs(dmax)), max(w[1], abs(dmean))
                    print(f"{name:34} {'A→B' if d == 0 else 'B→A':4} {sampling[0]:15}"
                          f" {m['samples']:>9} {m['max']:12.6f} {u['max']:12.6f} {100 * dmax:6.2f}%"
                          f" {m['mean']:12.6f} {u['mean']:12.6f} {100 * dmean:6.2f}%"
                          + ("" if m["samples"] == u["samples"] else f"  (ours: {u['samples']} samples)"))
                if sampling[0] == "default":
                    try:
                        again = meshlab(*reversed_plys, counts, sampling, diag)
                    except (RuntimeError, subprocess.TimeoutExpired):
                        again = []
                    for m, r in zip(ml, again):
                        self_noise[0] = max(self_noise[0], abs(r["max"] - m["max"]) / m["max"])
                        self_noise[1] = max(self_noise[1], abs(r["mean"] - m["mean"]) / m["mean"])
                sys.stdout.flush()
    print("\nlargest |relative difference| over all pairs and both directions:")
    for s in samplings:
        print(f"  {s[0]:15} max {100 * worst[s[0]][0]:.3f}%   mean {100 * worst[s[0]][1]:.3f}%")
    print(f"  MeshLab default against itself (faces reversed): max {100 * self_noise[0]:.3f}%"
          f"   mean {100 * self_noise[1]:.3f}%")
    if of_height:
        print("\nMeshLab's figures as % of the head height (fit→input is A→B):")
        for name, sampling, d, mx, mean in of_height:
            print(f"  {name:34} {d:4} {sampling:15} max {mx:6.3f}%   mean {mean:6.3f}%")
    if failures:
        print(f"  MeshLab failed on: {', '.join(sorted(set(failures)))}")


if __name__ == "__main__":
    main()
