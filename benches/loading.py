"""Scene-loading benchmark of issue 22: how long `montelux info` takes on large and hostile
scenes, and how much memory it uses.

Cases (generated in a temporary folder under /tmp, removed afterwards):

- ``flat-N``: one ``<scene>`` holding N ``<shape type="sphere">`` elements, each with its own
  radius, centre and diffuse BSDF (about 105 bytes an element), N = 8192, 32768, 100000;
- ``diamond-30``: 30 files, each including the next one twice (no cycle: 2^30 documents if
  expanded), which the loader must refuse quickly;
- ``dev-zero.ply``, ``urandom.obj``: a symbolic link to ``/dev/zero`` or ``/dev/urandom`` read as a
  mesh (must be refused without reading);
- ``bomb.serialized``: a `.serialized` mesh whose zlib stream inflates to 512 MiB of zeros
  (about 0.5 MiB on disk) under a header that declares it.

Each case runs the CLI in a child process with a time limit (``--timeout``, default 300 s);
the table gives the wall time, the child's peak RSS (``wait4``), the exit status and the last
line it printed. Results go to ``benches/RESULTS-loading.md`` (``--out``).

    python3 benches/loading.py [--bin PATH] [--timeout S] [--out FILE] [--sizes 8192,32768,100000]
                               [--label TITLE] [--append] [--rlimit-mb MiB]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def flat_scene(path: str, n: int) -> None:
    with open(path, "w") as f:
        f.write('<scene version="3.0.0">\n')
        for i in range(n):
            x, y, z = i % 97, (i // 97) % 89, i // (97 * 89)
            f.write(
                f'  <shape type="sphere"><float name="radius" value="0.{1 + i % 4}"/>'
                f'<point name="center" x="{x}" y="{y}" z="{z}"/>'
                f'<bsdf type="diffuse"/></shape>\n'
            )
        f.write("</scene>\n")


def diamond(folder: str, levels: int) -> str:
    for k in range(levels):
        with open(os.path.join(folder, f"level{k}.xml"), "w") as f:
            if k + 1 < levels:
                nxt = f"level{k + 1}.xml"
                f.write(
                    f'<scene version="3.0.0">\n  <include filename="{nxt}"/>\n  <include filename="{nxt}"/>\n</scene>\n'
                )
            else:
                f.write('<scene version="3.0.0">\n  <shape type="sphere"/>\n</scene>\n')
    return os.path.join(folder, "level0.xml")


def bomb(path: str, inflated: int) -> None:
    """A version-4 `.serialized` file whose one mesh declares V vertices and T triangles
    filling `inflated` bytes, and whose stream really inflates to that many zero bytes."""
    verts = inflated // 16  # 12 bytes of position a vertex, and V/3 triangles of 12 bytes
    tris = verts // 3
    head = struct.pack("<I", 0x1000) + b"bomb\0" + struct.pack("<QQ", verts, tris)
    comp = zlib.compressobj(9)
    chunks = [comp.compress(head)]
    zeros = bytes(1 << 20)
    left = verts * 12 + tris * 12
    while left > 0:
        chunks.append(comp.compress(zeros[: min(left, len(zeros))]))
        left -= min(left, len(zeros))
    chunks.append(comp.flush())
    data = b"\x1c\x04\x04\x00" + b"".join(chunks)
    with open(path, "wb") as f:
        f.write(data + struct.pack("<Q", 0) + struct.pack("<I", 1))


def run(cmd: list[str], timeout: float, rlimit_mb: int) -> dict:
    def limit() -> None:
        if rlimit_mb:
            import resource

            resource.setrlimit(resource.RLIMIT_AS, (rlimit_mb << 20, rlimit_mb << 20))

    t = time.perf_counter()
    p = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True, preexec_fn=limit
    )
    deadline = t + timeout
    timed_out = False
    while True:
        pid, status, usage = os.wait4(p.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() > deadline:
            os.killpg(p.pid, signal.SIGKILL)
            pid, status, usage = os.wait4(p.pid, 0)
            timed_out = True
            break
        time.sleep(0.02)
    wall = time.perf_counter() - t
    out = p.stdout.read().decode(errors="replace") if p.stdout else ""
    lines = [line for line in out.splitlines() if line.strip()]
    loaded = [line for line in lines if line.startswith("loaded in")]
    return {
        "wall": wall,
        "rss_mib": usage.ru_maxrss / 1024,
        "status": "timeout" if timed_out else str(os.waitstatus_to_exitcode(status)),
        "loaded": loaded[0] if loaded else "",
        "last": lines[-1] if lines else "",
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    ap.add_argument("--bin", default=os.path.join(target, "release", "montelux"), help="the montelux CLI binary")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per case")
    ap.add_argument("--out", default=os.path.join(ROOT, "benches", "RESULTS-loading.md"))
    ap.add_argument("--sizes", default="8192,32768,100000", help="element counts of the flat scenes")
    ap.add_argument("--label", default="", help="the section's title (e.g. which commit the binary is)")
    ap.add_argument("--append", action="store_true", help="add a section to --out instead of rewriting it")
    ap.add_argument("--rlimit-mb", type=int, default=0, help="address-space limit of each child (MiB; 0: none)")
    a = ap.parse_args()
    if not os.access(a.bin, os.X_OK):
        sys.exit(f"{a.bin}: no montelux binary (build it with cargo build --release -p montelux-cli, or pass --bin)")

    tmp = tempfile.mkdtemp(prefix="montelux-loading-", dir="/tmp")
    rows = []
    started = time.time()
    load_before = os.getloadavg()
    try:
        cases = []
        for n in [int(s) for s in a.sizes.split(",") if s]:
            path = os.path.join(tmp, f"flat-{n}.xml")
            flat_scene(path, n)
            cases.append((f"flat-{n} ({os.path.getsize(path) / 1e6:.1f} MB)", path))
        d = os.path.join(tmp, "diamond")
        os.mkdir(d)
        cases.append(("diamond-30 (2^30 documents if expanded)", diamond(d, 30)))
        for name, dev in [("dev-zero.ply", "/dev/zero"), ("urandom.obj", "/dev/urandom")]:
            link = os.path.join(tmp, name)
            os.symlink(dev, link)
            cases.append((f"{name} → {dev}", link))
        b = os.path.join(tmp, "bomb.serialized")
        bomb(b, 512 << 20)
        cases.append((f"bomb.serialized ({os.path.getsize(b) / 1e6:.2f} MB → 512 MiB declared)", b))
        for label, path in cases:
            r = run([a.bin, "info", path], a.timeout, a.rlimit_mb)
            r["case"] = label
            rows.append(r)
            print(
                f"{label:55s} {r['wall']:8.2f} s  {r['rss_mib']:8.1f} MiB  exit {r['status']:7s}  {(r['loaded'] or r['last'])[:150]}",
                flush=True,
            )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    git = subprocess.run(["git", "-C", ROOT, "log", "-1", "--format=%h"], capture_output=True, text=True).stdout.strip()
    cpu = ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), "")
    except OSError:
        pass
    fresh = not (a.append and os.path.exists(a.out))
    with open(a.out, "w" if fresh else "a") as f:
        if fresh:
            f.write("# Scene-loading benchmark (issue 22)\n\n")
            f.write("Written by `python3 benches/loading.py` (its docstring describes the cases): `montelux info` on\n")
            f.write("each scene, one child process per case. *wall s*: the child's run time; *output*: the CLI's\n")
            f.write("`loaded in` line, or its last line (an error).\n")
        f.write(f"\n## {a.label or a.bin}\n\n")
        f.write(
            f"- Date: {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC; total {time.time() - started:.0f} s; time limit {a.timeout:.0f} s a case.\n"
        )
        f.write(
            f"- Machine: {cpu or platform.processor()}, {os.cpu_count()} CPUs; {platform.platform()}. Shared with other jobs: load average "
            f"{' '.join(f'{x:.2f}' for x in load_before)} before, {' '.join(f'{x:.2f}' for x in os.getloadavg())} after.\n"
        )
        f.write(f"- Binary: `{a.bin}` (release profile); repository at {git}.\n")
        if a.rlimit_mb:
            f.write(f"- Each child ran with an address-space limit (RLIMIT_AS) of {a.rlimit_mb} MiB.\n")
        f.write("\n| case | wall s | peak RSS MiB | exit | output |\n|---|---:|---:|---|---|\n")
        for r in rows:
            text = (r["loaded"] or r["last"]).replace(tmp + "/", "")
            text = (text[:200] + "…" if len(text) > 200 else text).replace("|", "\\|")
            f.write(f"| {r['case']} | {r['wall']:.2f} | {r['rss_mib']:.0f} | {r['status']} | {text} |\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
