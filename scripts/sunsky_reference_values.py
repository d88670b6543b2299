#!/usr/bin/env python3
"""Mitsuba 3 values for the `sunsky` tests (crates/montelux/src/scene/emitters/sunsky.rs).

For three parameter sets this prints, as Rust constants, Mitsuba 3.9.1 scalar_rgb's
world sun direction (the `sun_direction` parameter it reports) and `emitter.eval` (the
radiance arriving along a world direction d, si.wi = −d) at 20 directions each: 4 inside
the sun's disk (its centre, and at 0.3, 0.6, 0.85 of its angular radius), 14 spread over
the sphere by a fixed seed (some below the horizon, where it is 0), 2 close to the sun.

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so \\
        /work/mitsuba-venv/bin/python scripts/sunsky_reference_values.py
"""

import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")

AXIS = [float(c) for c in np.array([0.3, 1.0, 0.2]) / np.linalg.norm([0.3, 1.0, 0.2])]
ROT = mi.ScalarTransform4f().rotate(AXIS, 35.0)

SETS = {
    "A": {"type": "sunsky", "sun_direction": [0.3, 0.5, 0.6]},
    "B": {
        "type": "sunsky",
        "turbidity": 6.5,
        "albedo": {"type": "rgb", "value": [0.1, 0.5, 0.8]},
        "complex_sun": True,
        "sun_aperture": 3.0,
        "sky_scale": 0.7,
        "sun_scale": 1.3,
        "to_world": ROT,
    },
    "C": {
        "type": "sunsky",
        "latitude": 48.85,
        "longitude": 2.35,
        "timezone": 1.0,
        "year": 2024,
        "month": 12,
        "day": 21,
        "hour": 9.5,
        "minute": 12.0,
        "second": 30.0,
        "turbidity": 9.3,
        "albedo": 0.9,
        "sun_aperture": 1.5,
    },
}


def frame(n):
    n = n / np.linalg.norm(n)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t = np.cross(n, a)
    t /= np.linalg.norm(t)
    return t, np.cross(n, t), n


def main():
    rng = np.random.default_rng(7)
    for name, d in SETS.items():
        e = mi.load_dict(d)
        params = mi.traverse(e)
        sun = np.array(params["sun_direction"], dtype=np.float64).ravel()
        half = np.radians(0.5 * d.get("sun_aperture", 0.5358))
        t, b, n = frame(sun)
        dirs = []
        for f in [0.0, 0.3, 0.6, 0.85]:
            a = f * half
            phi = rng.uniform(0, 2 * np.pi)
            dirs.append(np.cos(a) * n + np.sin(a) * (np.cos(phi) * t + np.sin(phi) * b))
        for _ in range(14):
            v = rng.normal(size=3)
            dirs.append(v / np.linalg.norm(v))
        for a in [3.0 * half, 0.08]:
            dirs.append(np.cos(a) * n + np.sin(a) * t)
        shown = {k: (f"rotate(axis {AXIS}, 35°)" if k == "to_world" else v) for k, v in d.items()}
        print(f"/// Set {name}: {shown}")
        print(f"const SUN_{name}: [f64; 3] = [{sun[0]:.9e}, {sun[1]:.9e}, {sun[2]:.9e}];")
        print(f"const EVAL_{name}: [([f64; 3], [f64; 3]); {len(dirs)}] = [")
        for v in dirs:
            si = mi.SurfaceInteraction3f()
            si.wi = mi.ScalarVector3f(-v)
            L = e.eval(si)
            print(f"    ([{v[0]:.12e}, {v[1]:.12e}, {v[2]:.12e}], [{L[0]:.9e}, {L[1]:.9e}, {L[2]:.9e}]),")
        print("];")


if __name__ == "__main__":
    main()
