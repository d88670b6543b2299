#!/usr/bin/env python3
"""Mitsuba 3 (scalar_rgb) values of a BSDF at fixed directions, printed as Rust literals for
the tests of crates/montelux/src/scene/bsdf/pplastic.rs and measured.rs.

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so \\
        /work/mitsuba-venv/bin/python scripts/mitsuba_bsdf_values.py pplastic
    ... scripts/mitsuba_bsdf_values.py measured FILE.bsdf
    ... scripts/mitsuba_bsdf_values.py measured-anisotropic 2|4

`measured-anisotropic R` writes (to a temporary file) the anisotropic test file of
measured.rs's `anisotropic_file(R, false)`, whose azimuths φ_i span 2π/R, and prints Mitsuba's
values for it; every table entry is 0.5 + (k mod 29)/29 in f32 for an integer k of its
indices, so the Rust test builds the same bytes.
"""

import sys

import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")

WIS = [
    [0.31448546, 0.104828484, 0.94345635],
    [0.91168463, -0.34188172, 0.22792116],
    [0.0, 0.0, 1.0],
    [-0.77849895, 0.62279916, 0.077849895],
]
WOS = [
    [-0.22792116, 0.34188172, 0.91168463],
    [0.13834289, 0.96840024, 0.20751435],
    [0.0, 0.0, 1.0],
    [0.5, -0.3, 0.8124038],
]
US = [(0.02, [0.4, 0.6]), (0.7, [0.13, 0.81]), (0.3, [0.9, 0.05]), (0.1, [0.62, 0.33])]


def f(v):
    """Shortest decimal of the f32 value (as Rust's f32 literals want them)."""
    t = str(np.float32(float(v)))
    return t if ("." in t or "e" in t or "inf" in t or "nan" in t) else t + ".0"


def vec(v):
    return "[" + ", ".join(f(x) for x in v) + "]"


def values(bsdf, extra_wos=None):
    ctx = mi.BSDFContext()
    si = mi.SurfaceInteraction3f()
    si.uv = [0.3, 0.7]
    evals, samples = [], []
    for wi in WIS:
        si.wi = mi.Vector3f(wi)
        wos = list(WOS)
        # the mirror direction, where the specular lobe peaks
        wos.append([-wi[0] * 0.98, -wi[1] * 0.98, 0.0])
        m = mi.Vector3f(wos[-1])
        m.z = (max(0.0, 1.0 - m.x * m.x - m.y * m.y)) ** 0.5
        wos[-1] = [float(m.x), float(m.y), float(m.z)]
        for wo in wos:
            w = mi.Vector3f(wo)
            e = bsdf.eval(ctx, si, w)
            p = bsdf.pdf(ctx, si, w)
            evals.append(f"({vec(wi)}, {vec(wo)}, {vec(e)}, {f(p)})")
        for u1, u2 in US:
            bs, weight = bsdf.sample(ctx, si, u1, mi.Point2f(u2))
            if bs.pdf > 0 and max(weight) > 0:
                samples.append(f"({vec(wi)}, {f(u1)}, {vec(u2)}, Some(({vec(bs.wo)}, {f(bs.pdf)}, {vec(weight)})))")
            else:
                samples.append(f"({vec(wi)}, {f(u1)}, {vec(u2)}, None)")
    print("evals: &[\n    " + ",\n    ".join(evals) + ",\n],")
    print("samples: &[\n    " + ",\n    ".join(samples) + ",\n],")


def anisotropic_fields(reduction):
    """The fields of measured.rs's `anisotropic_file`: 3 azimuths over [−π, −π + 2π/R]
    (where Mitsuba's mirroring takes every incident direction), 5 elevations, 8×8 tables;
    entry k of a table (row-major, plus `salt`) is 0.5 + (k·7 + salt mod 29)/29."""
    n, n_phi, n_theta = 8, 3, 5
    span = {2: np.pi, 4: np.pi / 2}[reduction]

    def table(shape, salt):
        k = np.arange(int(np.prod(shape)), dtype=np.int64).reshape(shape)
        return ((k * 7 + salt) % 29).astype(np.float32) / np.float32(29.0) + np.float32(0.5)

    return [
        ("description", np.frombuffer(b"montelux anisotropic test", np.uint8)),
        ("phi_i", np.array([-np.pi, -np.pi + span / 2, -np.pi + span], np.float32)),
        ("theta_i", np.array([0.0, 0.3, 0.6, 0.9, 1.2], np.float32)),
        ("ndf", table((n, n), 1)),
        ("sigma", table((n, n), 2)),
        ("vndf", table((n_phi, n_theta, n, n), 3)),
        ("luminance", table((n_phi, n_theta, n, n), 4)),
        ("rgb", table((n_phi, n_theta, 3, n, n), 5)),
        ("jacobian", np.ones(1, np.uint8)),
    ]


def main():
    which = sys.argv[1]
    if which == "pplastic":
        configs = [
            dict(
                type="pplastic",
                diffuse_reflectance=dict(type="rgb", value=[0.2, 0.5, 0.8]),
                specular_reflectance=dict(type="rgb", value=[0.9, 0.6, 0.3]),
                alpha=0.3,
            ),
            dict(type="pplastic", distribution="ggx", alpha=0.05, int_ior=1.5, ext_ior=1.2, sample_visible=False),
            dict(
                type="pplastic",
                distribution="ggx",
                alpha_u=0.1,
                alpha_v=0.4,
                eta=1.7,
                diffuse_reflectance=dict(type="rgb", value=[0.7, 0.3, 0.1]),
            ),
            dict(type="pplastic", distribution="beckmann", alpha=0.6, int_ior="diamond", ext_ior="water"),
        ]
        for c in configs:
            print("//", c)
            values(mi.load_dict(c))
    elif which == "measured":
        values(mi.load_dict(dict(type="measured", filename=sys.argv[2])))
    elif which == "measured-anisotropic":
        import os
        import tempfile

        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        from make_references import tensor_file_bytes

        path = os.path.join(tempfile.mkdtemp(), "anisotropic.bsdf")
        with open(path, "wb") as out:
            out.write(tensor_file_bytes(anisotropic_fields(int(sys.argv[2]))))
        values(mi.load_dict(dict(type="measured", filename=path)))


if __name__ == "__main__":
    main()
