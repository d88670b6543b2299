"""Instancing benchmark (issue 19): a scene of N instances of one M-triangle mesh loads and
renders in the memory of one copy plus the instances.

Generates (in a temporary folder, removed afterwards) a binary PLY of a UV sphere of about
M triangles and Mitsuba 3 scenes holding it in a ``shapegroup`` placed by N ``instance``s
(random rotations, non-uniform scales, on a grid), plus the same mesh as one plain shape
(the one-copy baseline), then runs the CLI in a child process per case:

- ``montelux info`` (load + BVH build): wall time, peak RSS (``wait4``), the BVH line;
- ``montelux render`` at 64×64 pixels, --spp samples, 2 threads: wall time, peak RSS, its summary.

    python3 benches/instancing.py [--bin PATH] [--tris 100000] [--instances 1,100,10000]
                                  [--spp 4] [--out FILE]
"""

from __future__ import annotations

import argparse
import math
import os
import random
import shutil
import struct
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def uv_sphere_ply(path: str, tris: int) -> int:
    n = max(4, int(math.sqrt(tris / 2)))
    verts = [(0.0, 0.0, 1.0)]
    for i in range(1, n):
        th = math.pi * i / n
        for j in range(n):
            ph = 2 * math.pi * j / n
            verts.append((math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)))
    verts.append((0.0, 0.0, -1.0))
    faces = []
    ring = lambda i, j: 1 + (i - 1) * n + (j % n)
    for j in range(n):
        faces.append((0, ring(1, j), ring(1, j + 1)))
    for i in range(1, n - 1):
        for j in range(n):
            a, b, c, d = ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)
            faces += [(a, b, c), (a, c, d)]
    last = len(verts) - 1
    for j in range(n):
        faces.append((last, ring(n - 1, j + 1), ring(n - 1, j)))
    with open(path, "wb") as f:
        f.write(
            (
                "ply\nformat binary_little_endian 1.0\n"
                f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
                f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
            ).encode()
        )
        f.write(b"".join(struct.pack("<3f", *v) for v in verts))
        f.write(b"".join(struct.pack("<B3i", 3, *t) for t in faces))
    return len(faces)


HEAD = """<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="3"/></integrator>
  <sensor type="perspective"><float name="fov" value="50"/>
    <transform name="to_world"><lookat origin="{cx}, {cy}, {cz}" target="{tx}, 0, {tz}" up="0, 1, 0"/></transform>
    <sampler type="independent"><integer name="sample_count" value="4"/></sampler>
    <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="64"/></film></sensor>
  <emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>
  <shape type="rectangle"><transform name="to_world"><scale value="1000"/><rotate x="1" angle="-90"/></transform></shape>
"""


def scene(path: str, n: int, grouped: bool) -> None:
    rng = random.Random(1)
    side = max(1, math.ceil(math.sqrt(n)))
    span = 3.0 * side
    with open(path, "w") as f:
        f.write(HEAD.format(cx=-0.2 * span, cy=0.35 * span + 3, cz=-0.2 * span, tx=span / 2, tz=span / 2))
        mesh = '<shape type="ply"><string name="filename" value="mesh.ply"/><bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.4, 0.3"/></bsdf></shape>\n'
        if not grouped:
            f.write(
                mesh.replace(
                    '<shape type="ply">', '<shape type="ply"><transform name="to_world"><translate y="1"/></transform>'
                )
            )
        else:
            f.write(f'<shape type="shapegroup" id="g">{mesh}</shape>\n')
            for k in range(n):
                x, z = 3.0 * (k % side), 3.0 * (k // side)
                s = [0.5 + rng.random() for _ in range(3)]
                f.write(
                    f'<shape type="instance"><ref id="g"/><transform name="to_world"><scale x="{s[0]:.3f}" y="{s[1]:.3f}" z="{s[2]:.3f}"/>'
                    f'<rotate x="{rng.random():.3f}" y="{rng.random():.3f}" z="{rng.random() + 0.1:.3f}" angle="{360 * rng.random():.1f}"/>'
                    f'<translate x="{x}" y="1.5" z="{z}"/></transform></shape>\n'
                )
        f.write("</scene>\n")


def run(cmd: list[str], cwd: str) -> dict:
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    return {"wall_s": time.perf_counter() - t, "rss_mib": usage.ru_maxrss / 1024, "status": status, "out": out}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "montelux"))
    ap.add_argument("--tris", type=int, default=100_000)
    ap.add_argument("--instances", default="1,100,10000")
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--out", default=None, help="append the Markdown table to this file")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="montelux-instancing-")
    rows = []
    try:
        tris = uv_sphere_ply(os.path.join(tmp, "mesh.ply"), a.tris)
        cases = [("one plain copy", 1, False)] + [(f"{n} instances", n, True) for n in map(int, a.instances.split(","))]
        for name, n, grouped in cases:
            path = os.path.join(tmp, f"s{n}{'g' if grouped else ''}.xml")
            scene(path, n, grouped)
            info = run([a.bin, "info", path], tmp)
            bvh = next(
                (l for l in info["out"].splitlines() if l.startswith("BVH")), info["out"].strip().splitlines()[-1]
            )
            render = run(
                [a.bin, "render", path, "--spp", str(a.spp), "--threads", "2", "-o", os.path.join(tmp, "out.exr")],
                tmp,
            )
            last = render["out"].strip().splitlines()[-1] if render["out"].strip() else ""
            rows.append((name, tris, info, bvh, render, last))
            print(
                f"{name}: info {info['wall_s']:.2f} s {info['rss_mib']:.0f} MiB; render {render['wall_s']:.2f} s {render['rss_mib']:.0f} MiB\n  {bvh}\n  {last}",
                flush=True,
            )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    lines = [
        f"\n## Instancing: N instances of a {rows[0][1]}-triangle mesh ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})\n",
        "| case | info: wall s | info: peak RSS MiB | render (64×64, 2 threads): wall s | render: peak RSS MiB | BVH |",
        "|---|---|---|---|---|---|",
    ]
    for name, _, info, bvh, render, _ in rows:
        lines.append(
            f"| {name} | {info['wall_s']:.2f} | {info['rss_mib']:.0f} | {render['wall_s']:.2f} | {render['rss_mib']:.0f} | {bvh} |"
        )
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        with open(a.out, "a") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
