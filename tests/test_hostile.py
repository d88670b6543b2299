"""Hostile inputs through the Python face (issue 22): a file of the wrong type, a zlib bomb
and a device read in bounded memory, a parameter the scene does not use, values that used to
be accepted (a non-positive IOR) or misreported (a huge radius), and Ctrl-C during a load.
Each error is a ValueError naming the file, line or parameter."""

import signal
import struct
import subprocess
import sys
import textwrap
import zlib
from pathlib import Path

import pytest

import montelux as ml

ROOT = Path(__file__).resolve().parents[1]
CORNELL = ROOT / "crates" / "montelux" / "scenes" / "cornell-box.xml"


def run_limited(code: str, extra_mib: int = 256, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run `code` in a fresh Python that has imported montelux, with its address space capped
    at `extra_mib` MiB above its size at that point (RLIMIT_AS): an allocation beyond it fails
    (a Rust allocation failure aborts the process)."""
    prelude = textwrap.dedent(
        f"""
        import resource
        import montelux as ml
        with open("/proc/self/status") as f:
            vm = next(int(line.split()[1]) for line in f if line.startswith("VmSize:")) * 1024
        limit = vm + {extra_mib} * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        """
    )
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)], capture_output=True, text=True, timeout=timeout
    )


def serialized_bomb(path: Path, inflated: int) -> None:
    """A .serialized mesh whose header declares `inflated` bytes of data and whose zlib stream
    really inflates to that many zeros (about 1000:1)."""
    verts = inflated // 16
    tris = verts // 3
    comp = zlib.compressobj(9)
    parts = [comp.compress(struct.pack("<I", 0x1000) + b"bomb\0" + struct.pack("<QQ", verts, tris))]
    zeros = bytes(1 << 20)
    left = verts * 12 + tris * 12
    while left > 0:
        parts.append(comp.compress(zeros[: min(left, len(zeros))]))
        left -= len(zeros)
    parts.append(comp.flush())
    path.write_bytes(b"\x1c\x04\x04\x00" + b"".join(parts) + struct.pack("<QI", 0, 1))


def test_a_file_of_the_wrong_type_is_not_echoed(tmp_path):
    passwd = tmp_path / "passwd.obj"
    passwd.write_text(
        "v root:x:0:0:root:/root:/bin/bash:SECRET-TAIL-of-the-line\nv daemon:x:1:1::/usr/sbin:/usr/sbin/nologin\n"
    )
    with pytest.raises(ValueError, match="passwd.obj") as e:
        ml.load_scene(passwd)
    msg = str(e.value)
    assert "SECRET" not in msg and "is not a number" in msg, msg
    quoted = msg.split('"')[1]
    assert len(quoted) <= 33, msg  # 32 characters and the cut mark


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc: Linux")
def test_a_zlib_bomb_and_a_device_are_refused_in_bounded_memory(tmp_path):
    bomb = tmp_path / "bomb.serialized"
    serialized_bomb(bomb, 512 << 20)
    assert bomb.stat().st_size < 1 << 20
    zero = tmp_path / "zero.ply"
    zero.symlink_to("/dev/zero")
    r = run_limited(
        f"""
        for path, want in [({str(bomb)!r}, "more than 64 times"), ({str(zero)!r}, "a character device")]:
            try:
                ml.load_scene(path)
            except ValueError as e:
                assert path in str(e) and want in str(e), str(e)
                print("refused:", e)
            else:
                raise SystemExit(path + " loaded")
        """
    )
    assert r.returncode == 0, r.stderr + r.stdout
    assert r.stdout.count("refused:") == 2, r.stdout


def test_an_unused_parameter_is_an_error():
    with pytest.raises(ValueError, match=r"unused parameter \$resx=\"96\".*spp, res, max_depth"):
        ml.load_scene(CORNELL, resx=96)
    with pytest.raises(ValueError, match=r"\$resx"):
        ml.Scene.cornell_box(resx=96)
    assert ml.load_scene(CORNELL, res=96).summary()["width"] == 96


@pytest.mark.parametrize("plugin", ["dielectric", "roughdielectric", "thindielectric"])
@pytest.mark.parametrize("name, value", [("int_ior", "-1.5"), ("ext_ior", "0")])
def test_a_non_positive_ior_is_refused(tmp_path, plugin, name, value):
    f = tmp_path / "glass.xml"
    f.write_text(
        f'<scene version="3.0.0">\n  <shape type="sphere">\n    <bsdf type="{plugin}">\n      <float name="{name}" value="{value}"/>\n    </bsdf>\n  </shape>\n</scene>\n'
    )
    with pytest.raises(ValueError, match=rf"glass\.xml:4: .*{name}.*> 0"):
        ml.load_scene(f)


def test_a_huge_radius_is_too_large(tmp_path):
    f = tmp_path / "big.xml"
    f.write_text(
        '<scene version="3.0.0">\n  <shape type="sphere"><float name="radius" value="1e30"/></shape>\n</scene>\n'
    )
    with pytest.raises(ValueError, match=r"big\.xml:2: .*too large"):
        ml.load_scene(f)


@pytest.mark.skipif(not hasattr(signal, "SIGINT") or sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_a_load(tmp_path):
    big = tmp_path / "big.xml"
    with open(big, "w") as f:
        f.write('<scene version="3.0.0">\n')
        for i in range(400_000):
            f.write(
                f'  <shape type="sphere"><float name="radius" value="0.1"/><point name="center" x="{i % 1000}" y="{i // 1000}" z="0"/></shape>\n'
            )
        f.write("</scene>\n")
    code = f"import montelux as ml, sys\nprint('ready', flush=True)\nml.load_scene({str(big)!r})\nprint('loaded', flush=True)\n"
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    import time

    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert "loaded" not in out, out
    assert "KeyboardInterrupt" in err and "interrupted: loading stopped" in err and "big.xml" in err, err
