"""Allocations too large for the machine come back as MemoryError, not as a Rust panic
(PanicException) or an abort of the interpreter. Each case runs in a child interpreter under
an address-space limit (resource.RLIMIT_AS), so the test cannot take the machine's memory."""

import re
import subprocess
import sys
import textwrap

import pytest

resource = pytest.importorskip("resource")

CASES = {
    "points": "ml.points(2**32 - 1, 1000)",
    "integrate": "ml.integrate(lambda x: x[:, 0], domain=[(0, 1)] * 1000, n=10**8, batch=10**8)",
    "intersect": "box.intersect(o, d)",
    "occluded": "box.occluded(o, d, np.ones(len(o), np.float32))",
    "warp": "ml.warp.uniform_disk(np.zeros((2, 2)))  # small: must work under the limit too",
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_allocation_failure_is_memory_error(name):
    code = textwrap.dedent(
        f"""
        import resource
        import numpy as np
        import montelux as ml
        box = ml.Scene.cornell_box(res=16)
        o = np.zeros((30_000_000, 3), np.float32); o[:, 2] = 3.9
        d = np.zeros((30_000_000, 3), np.float32); d[:, 2] = -1
        used = int(open("/proc/self/statm").read().split()[0]) * resource.getpagesize()
        limit = used + ({16 if name == "occluded" else 200} << 20)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        try:
            {CASES[name]}
            print("ok")
        except MemoryError as e:
            print("MemoryError", e)
        """
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, f"the interpreter died ({p.returncode}):\n{p.stderr[-3000:]}"
    assert "PanicException" not in p.stderr and "panicked" not in p.stderr, p.stderr
    want = "ok" if name == "warp" else "MemoryError"
    assert p.stdout.startswith(want), (p.stdout, p.stderr[-2000:])


def test_a_film_too_large_is_refused_naming_its_size_and_bytes():
    """A film that cannot fit in the memory the process may have (MemAvailable, RLIMIT_AS) is
    refused before it is allocated, with a ValueError naming width×height and the bytes it
    needs (a 100,000² film used to abort the interpreter); one that fits still renders under
    the same limit."""
    with pytest.raises(
        ValueError, match=r"100000×100000 pixels needs about [\d.]+ GiB \((\d+) bytes, (\d+) a pixel\)"
    ) as refused:
        ml_render_box(100000)
    total, per_pixel = map(int, re.search(r"\((\d+) bytes, (\d+) a pixel\)", str(refused.value)).groups())
    # the film's 64 bytes a pixel and the 28 of its image (R, G, B, 3 errors, spp as f32)
    assert per_pixel <= 64 + 28 and total >= 10**10 * 64, str(refused.value)
    code = textwrap.dedent(
        """
        import resource
        import montelux as ml
        used = int(open("/proc/self/statm").read().split()[0]) * resource.getpagesize()
        limit = used + (768 << 20)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        print(ml.render(ml.Scene.cornell_box(res=16), spp=2).image.shape)
        try:
            ml.render(ml.Scene.cornell_box(res=6000), spp=1)
            print("rendered")
        except ValueError as e:
            print("ValueError", e)
        """
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, f"the interpreter died ({p.returncode}):\n{p.stderr[-3000:]}"
    lines = p.stdout.splitlines()
    assert lines[0] == "(16, 16, 3)", (p.stdout, p.stderr[-2000:])
    assert lines[1].startswith("ValueError") and "6000×6000" in lines[1] and "bytes" in lines[1], p.stdout


def ml_render_box(res):
    import montelux as ml

    return ml.render(ml.Scene.cornell_box(res=res), spp=1)


def test_a_render_without_error_bars_has_the_same_image_and_no_stderr(tmp_path):
    import numpy as np

    import montelux as ml

    box = ml.Scene.cornell_box(res=16)
    with_bars = ml.render(box, spp=4, seed=3)
    without = ml.render(box, spp=4, seed=3, error_bars=False)
    assert np.array_equal(with_bars.image, without.image)
    assert np.isfinite(with_bars.stderr).all() and np.isnan(without.stderr).all()
    without.save(tmp_path / "box.exr")
    assert ml.read_image(tmp_path / "box.exr")[1] == ["R", "G", "B"]
