#!/usr/bin/env python3
"""Write crates/montelux/data/sunsky/sunsky_rgb.bin: the RGB tables of the `sunsky` emitter.

The figures are Hosek & Wilkie's published fitted data (sky: "An Analytic Model for Full
Spectral Sky-Dome Radiance", SIGGRAPH 2012; sun: "Adding a Solar-Radiance Function to the
Hosek-Wilkie Skylight Model", CG&A 2013; 3-clause BSD, see data/sunsky/LICENSE.md) in the
form Mitsuba 3 ships them (mitsuba/data/sunsky/sunsky_datasets.bin and sampling_data.bin,
Mitsuba 3 is 3-clause BSD as well). This script reads those two files with Mitsuba's
`TensorFile` and writes them as one little-endian f32 file (Mitsuba itself evaluates them
in f32), so that a plain clone renders `sunsky` without Mitsuba installed.

Layout (all little-endian): the 8 bytes b"MLSUNSKY", u32 version (1), u32 table count (4),
then per table: u32 ndim, ndim × u32 dims, then prod(dims) f32 in C order. Tables, in order:

  sky_params [10 turbidity, 2 albedo, 6 Bézier control points, 3 RGB, 9 parameters A…I]
  sky_rad    [10, 2, 6, 3]              the Hosek–Wilkie expected-value radiance L_M
  sun_rad    [10 turbidity, 45 elevation segments, 3 RGB, 4 powers of x, 6 powers of cos ψ]
                                         (complex_sun: limb darkening baked in, as Mitsuba's RGB data)
  sun_irrad  [10 turbidity, 30 elevations (2°, 5°, … 89°), 3 RGB]
             the tabulated solar irradiance spectra (11 wavelengths 320…720 nm) reduced to
             linear sRGB as Mitsuba's RGB mode does: mean over the 11 channels of
             linear_rgb_rec(λ) · E(λ) (Mitsuba's CIE 1931 sRGB response, zero below 360 nm).

Run (needs the Mitsuba pip wheel):

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so \\
        /work/mitsuba-venv/bin/python scripts/sunsky_data.py
"""

import os
import struct
import sys

import drjit as dr
import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "montelux", "data", "sunsky", "sunsky_rgb.bin")


def main():
    src = os.path.join(os.path.dirname(mi.__file__), "data", "sunsky")
    datasets = mi.TensorFile(os.path.join(src, "sunsky_datasets.bin"))
    sampling = mi.TensorFile(os.path.join(src, "sampling_data.bin"))

    def field(tf, name):
        f = tf[name]
        kind = dr.scalar.TensorXf64 if str(f.dtype).endswith("Float64") else dr.scalar.TensorXf
        return np.array(f.to(kind), dtype=np.float64)

    sky_params = field(datasets, "sky_params_rgb")
    sky_rad = field(datasets, "sky_rad_rgb")
    sun_rad = field(datasets, "sun_rad_rgb")
    sun_irr_spec = field(sampling, "sun_irradiance")  # [10, 30, 11]
    assert sky_params.shape == (10, 2, 6, 3, 9), sky_params.shape
    assert sky_rad.shape == (10, 2, 6, 3), sky_rad.shape
    assert sun_rad.shape == (10, 45, 3, 4, 6), sun_rad.shape
    assert sun_irr_spec.shape == (10, 30, 11), sun_irr_spec.shape

    wavelengths = 320.0 + 40.0 * np.arange(11)
    rgb_rec = np.array([list(mi.linear_rgb_rec(float(w))) for w in wavelengths])  # [11, 3]
    sun_irr = np.einsum("tek,kc->tec", sun_irr_spec, rgb_rec) / 11.0

    tables = [sky_params, sky_rad, sun_rad, sun_irr]
    out = bytearray(b"MLSUNSKY")
    out += struct.pack("<II", 1, len(tables))
    for t in tables:
        out += struct.pack("<I", t.ndim)
        out += struct.pack(f"<{t.ndim}I", *t.shape)
        out += t.astype("<f4").tobytes(order="C")
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "wb") as f:
        f.write(out)
    print(f"wrote {OUT}: {len(out)} bytes", file=sys.stderr)


if __name__ == "__main__":
    main()
