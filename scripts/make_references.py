#!/usr/bin/env python3
"""Mitsuba 3 references for the in-repository validation set, scenes/validation/.

For each scene `scenes/validation/<name>.xml` this renders, with Mitsuba 3 wrapping the
scene's own integrator in Mitsuba's `moment` integrator:

- `refs/<name>.exr`      the RGB mean image;
- `refs/<name>_var.exr`  the per-sample variance E[x²] − E[x]², computed in CIE XYZ (the
                         `moment` integrator's first and second moments are XYZ) and stored
                         converted back to RGB with the inverse of the linear sRGB → XYZ
                         matrix, the convention of ../shared/scenes/README.md (so a channel
                         can be negative in RGB);
- `refs/refs.json`       per scene: spp, Mitsuba version and variant, seconds, passes, and
                         where it is not the default 32,000,000, "test_samples": the total
                         samples (spp · pixels) that crates/montelux/tests/validation_scenes.rs
                         renders of the scene.

The render is split into passes of `--pass-spp` samples (seeds 0, 1, 2, …) whose raw film
sums (Σ w·x, Σ w·x², Σ w: Mitsuba's splatting film, gaussian filter) are added in float64
before dividing, so the result is exactly one render of `--spp` samples per pixel.

A scene whose integrator is Mitsuba's `ptracer` (an AdjointIntegrator) cannot be wrapped in
`moment` (it has no per-camera-sample `sample`: its light paths splat anywhere). Its passes
are independent renders of n = --pass-spp light paths per pixel (seeds 0, 1, 2, …, the
last pass as large as the others so that all are alike), each developed to an image I_k
(the ptracer's film is a plain sum of splats, already normalised by its spp); the
reference is their mean and the per-sample variance is n · s², s² the unbiased sample
variance of the I_k over the K passes per pixel (computed in CIE XYZ and stored in RGB as
above): the variance of one pass is that of the mean of its n samples, so n · Var I_k is
the variance a render of spp samples divides by spp. With K ≈ 300 passes the variance
itself is known to ≈ √(2/K) ≈ 8 %. One light path splats into many pixels (the filter's
taps, and every vertex it connects), so neighbouring pixels of a pass are correlated and
an 8×8 block mean varies more than its pixels' variances say (≈ 2.4× for the Gaussian of
σ = ½). So these scenes also get refs/<name>_blockvar.exr: over each whole 8×8 block the
constant 64 · n · s_b², s_b² the unbiased variance of the block's mean over the passes, so
that the block test's var_b/(64·spp) is the variance of a block mean at spp samples (the
pixels outside whole blocks keep their own variance); refs.json names it "block_var".

It also writes the scenes' assets (assets/tiles.png, holes.png, bumps.png, sky.exr, slide.exr, the
mesh ico.obj, the volume grids smoke.vol, blocks.vol, smoke_rgb.vol, albedo.vol and
weight.vol and the SDF grid blob_sdf.vol in Mitsuba's binary .vol format, the PLY of
ellipsoids ellipsoids.ply and the measured BRDF ggx_copper.bsdf (an RGL-format tensor file of
an analytic GGX conductor, `measured_bsdf`); all made with numpy, deterministic) when they
are missing, or always with --assets. The references depend on them: after rewriting one,
rerender every scene that uses it.

How to rerun (once: a venv outside the repository, and Debian's LLVM 19 for the LLVM
variant; LLVM 15 aborts, and `--variant scalar_rgb` needs nothing but is ~2.5× slower):

    python3 -m venv /work/mitsuba-venv
    /work/mitsuba-venv/bin/pip install mitsuba numpy
    apt-get install -y libllvm19
    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so \\
        nice /work/mitsuba-venv/bin/python scripts/make_references.py [--scenes box,env] [--spp 32768]

With --scenes only those are rerendered; the other entries of refs.json are kept. The
Rust test renders test_samples / pixels spp per scene: 32,000,000 samples by default, and
8,000,000 for the participating-media scenes `media_*`, the particle tracer's `ptracer`, the
`sdf_*` / `ellipsoids_*` scenes and the others listed in TEST_SAMPLES (volumetric paths and
light paths are slower, and the test suite has a time budget). The default reference spp is
4 · max(test_samples, 32,000,000) / pixels rounded up to a multiple of --pass-spp (31,488
at 64×64, 80,128 at 40×40), unless --spp is given: at least 4× the test's spp, as its
block test wants, and for the media scenes 16×, so that their references would also serve
a test at the default 32,000,000.
"""

import argparse
import datetime
import json
import math
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DIR = os.path.join(ROOT, "scenes", "validation")
REFS = os.path.join(DIR, "refs")
ASSETS = os.path.join(DIR, "assets")

# rows of the linear sRGB -> XYZ matrix (../shared/scenes/README.md)
SRGB_TO_XYZ = np.array([[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]])
XYZ_TO_SRGB = np.linalg.inv(SRGB_TO_XYZ)

# total samples the Rust test renders of a scene (spp = test_samples / pixels), by name prefix;
# refs.json records it where it differs from the default
DEFAULT_TEST_SAMPLES = 32_000_000
TEST_SAMPLES = {"media_": 8_000_000, "pplastic": 8_000_000, "measured": 8_000_000}
TEST_SAMPLES["projector"] = 8_000_000
TEST_SAMPLES["envmap_mis"] = 8_000_000
TEST_SAMPLES["sunsky"] = 8_000_000
TEST_SAMPLES["instances"] = 8_000_000
TEST_SAMPLES["ptracer"] = 8_000_000
TEST_SAMPLES["sdf_"] = 8_000_000
TEST_SAMPLES["ellipsoids_"] = 8_000_000
TEST_SAMPLES["curves"] = 4_000_000
TEST_SAMPLES["hair"] = 4_000_000
TEST_SAMPLES["bspline_curves"] = 8_000_000


def samples_in_test(name):
    return next((n for prefix, n in TEST_SAMPLES.items() if name.startswith(prefix)), DEFAULT_TEST_SAMPLES)


# ------------------------------------------------------------------------------ textures


def tiles_png():
    """32×32 sRGB tiles: 4×4 tiles of 8 px, colours alternating, 1-px grout, light noise."""
    rng = np.random.default_rng(1)
    img = np.zeros((32, 32, 3))
    palette = np.array([[0.85, 0.80, 0.70], [0.55, 0.25, 0.18], [0.30, 0.45, 0.55], [0.75, 0.70, 0.35]])
    for ty in range(4):
        for tx in range(4):
            img[ty * 8 : (ty + 1) * 8, tx * 8 : (tx + 1) * 8] = palette[(tx + 2 * ty) % 4]
    img *= 0.9 + 0.1 * rng.random((32, 32, 1))
    img[::8, :] = 0.15
    img[:, ::8] = 0.15
    return np.round(img * 255).astype(np.uint8)


def holes_png():
    """64×64 greyscale opacity: 1 (opaque) with a 3×3 grid of round holes, soft 2-px edges."""
    y, x = np.mgrid[0:64, 0:64] + 0.5
    op = np.ones((64, 64))
    for cy in (12, 32, 52):
        for cx in (12, 32, 52):
            r = np.hypot(x - cx, y - cy)
            op = np.minimum(op, np.clip((r - 6.5) / 2.0, 0, 1))
    return np.round(op * 255).astype(np.uint8)[..., None]


def sky_exr():
    """64×32 lat-long sky (Mitsuba's envmap layout: row 0 is up, +y): blue zenith, bright
    horizon, a broad warm glow (peak ~4× the mean), dark ground below the horizon."""
    h, w = 32, 64
    theta = (np.arange(h) + 0.5) / h * np.pi  # from +y
    phi = (np.arange(w) + 0.5) / w * 2 * np.pi
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    up = np.cos(th)
    zenith, horizon, ground = np.array([0.25, 0.4, 0.9]), np.array([0.9, 0.85, 0.8]), np.array([0.12, 0.1, 0.08])
    t = np.clip(up, 0, 1)[..., None] ** 0.5
    img = np.where(up[..., None] > 0, horizon * (1 - t) + zenith * t, ground)
    # Mitsuba's envmap direction for (u, v): (sin θ sin φ', cos θ, −sin θ cos φ') with φ' = 2πu; a
    # glow around a direction above the horizon
    d = np.stack([np.sin(th) * np.sin(ph), np.cos(th), -np.sin(th) * np.cos(ph)], -1)
    g = np.array([0.5, 0.6, 0.62])
    g /= np.linalg.norm(g)
    c = np.clip(d @ g, 0, 1)
    img = img + (c**16)[..., None] * np.array([3.0, 2.6, 1.8])
    return img.astype(np.float32)


def slide_exr():
    """8×6 float slide for the projector (row 0 at the top): a colour ramp across, a bright
    diagonal bar and a dark frame, so that a flipped or transposed projection shows."""
    h, w = 6, 8
    y, x = np.mgrid[0:h, 0:w]
    img = np.stack([0.2 + 0.8 * x / (w - 1), 0.3 + 0.5 * y / (h - 1), 0.9 - 0.7 * x / (w - 1)], -1)
    img[x == y + 1] = [1.6, 1.5, 1.2]
    img[0, :] = img[:, 0] = 0.05
    return img.astype(np.float32)


def bumps_png():
    """64×64 greyscale height map: smooth diagonal ripples (3 periods) times a slow bump."""
    y, x = (np.mgrid[0:64, 0:64] + 0.5) / 64
    hgt = 0.5 + 0.3 * np.sin(2 * np.pi * 3 * (x + y)) + 0.2 * np.cos(2 * np.pi * x) * np.cos(2 * np.pi * y)
    return np.round(np.clip(hgt, 0, 1) * 255).astype(np.uint8)[..., None]


def hair_curves_txt():
    """Curve control points ("x y z radius" lines, a blank line between curves) for the
    `curves` scene: a lock of 24 wavy fibres along x (radius tapering 0.022 -> 0.012);
    deterministic (no random numbers)."""
    lines = []
    for i in range(24):
        y = 0.12 + 0.5 * i / 23.0
        z = 0.06 * math.sin(2.3 * i)
        for k in range(14):
            x = -0.9 + 1.8 * k / 13.0
            lines.append(
                " ".join(
                    f"{v:.6f}"
                    for v in (
                        x,
                        y + 0.05 * math.sin(4.0 * x + 0.7 * i),
                        z + 0.04 * math.cos(3.0 * x + i),
                        0.022 - 0.010 * k / 13.0,
                    )
                )
            )
        lines.append("")
    return "\n".join(lines)


def strands_txt():
    """Three thick arched strands (radius 0.05) for the `curves` scene, as hair_curves.txt."""
    lines = []
    for j in range(3):
        for k in range(9):
            a = math.pi * k / 8.0
            lines.append(
                " ".join(
                    f"{v:.6f}" for v in (-0.55 + 0.5 * j + 0.25 * math.cos(a), 0.05 + 0.25 * math.sin(a), -0.35, 0.05)
                )
            )
        lines.append("")
    return "\n".join(lines)


def bspline_strands_txt():
    """Cubic B-spline curves for the `bspline_curves` scene (same format as hair_curves.txt):
    a thick arch whose radius swells from 0.03 to 0.09, a wave of constant radius 0.045
    lying on the floor, a short tube pointing at the camera (radius 0.07, its open mouth in
    view), and a coil of radius 0.025 tapering to 0 at its top (a closed tip)."""
    curves = []
    curves.append(
        [
            (
                -0.85 + 0.9 * k / 7.0,
                0.04 + 0.32 * math.sin(math.pi * k / 7.0),
                -0.35 + 0.08 * math.cos(2.0 * k),
                0.03 + 0.06 * math.sin(math.pi * k / 7.0),
            )
            for k in range(8)
        ]
    )
    curves.append(
        [(-0.35 + 0.95 * k / 9.0, 0.05, 0.15 + 0.14 * math.sin(2.4 * math.pi * k / 9.0), 0.045) for k in range(10)]
    )
    curves.append([(0.42 + 0.05 * k, 0.22 + 0.05 * k, -0.45 + 0.2 * k, 0.07) for k in range(4)])
    curves.append(
        [
            (
                0.5 + 0.14 * math.cos(1.1 * k),
                0.03 + 0.035 * k,
                -0.05 + 0.14 * math.sin(1.1 * k),
                0.025 if k < 9 else 0.0,
            )
            for k in range(12)
        ]
    )
    lines = []
    for c in curves:
        lines += [" ".join(f"{v:.6f}" for v in pt) for pt in c]
        lines.append("")
    return "\n".join(lines)


def ico_obj():
    """An icosahedron subdivided once (42 vertices, 80 faces) on the unit sphere, with
    vertex normals, as OBJ text: a smooth-shaded mesh with a faceted outline."""
    t = (1 + 5**0.5) / 2
    v = [
        (-1, t, 0),
        (1, t, 0),
        (-1, -t, 0),
        (1, -t, 0),
        (0, -1, t),
        (0, 1, t),
        (0, -1, -t),
        (0, 1, -t),
        (t, 0, -1),
        (t, 0, 1),
        (-t, 0, -1),
        (-t, 0, 1),
    ]
    f = [
        (0, 11, 5),
        (0, 5, 1),
        (0, 1, 7),
        (0, 7, 10),
        (0, 10, 11),
        (1, 5, 9),
        (5, 11, 4),
        (11, 10, 2),
        (10, 7, 6),
        (7, 1, 8),
        (3, 9, 4),
        (3, 4, 2),
        (3, 2, 6),
        (3, 6, 8),
        (3, 8, 9),
        (4, 9, 5),
        (2, 4, 11),
        (6, 2, 10),
        (8, 6, 7),
        (9, 8, 1),
    ]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    mid = {}

    def midpoint(a, b):
        key = (min(a, b), max(a, b))
        if key not in mid:
            m = verts[a] + verts[b]
            verts.append(m / np.linalg.norm(m))
            mid[key] = len(verts) - 1
        return mid[key]

    faces = []
    for a, b, c in f:
        ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
        faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
    lines = ["# icosphere (1 subdivision), made by scripts/make_references.py"]
    for p in verts:
        lines.append("v {:.6f} {:.6f} {:.6f}".format(*p))
    for p in verts:
        lines.append("vn {:.6f} {:.6f} {:.6f}".format(*p))
    for a, b, c in faces:
        lines.append("f " + " ".join(f"{i + 1}//{i + 1}" for i in (a, b, c)))
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------ volumes


def vol_bytes(data, bbox):
    """Mitsuba's binary .vol grid: 'VOL', version 3, int32 encoding 1 (float32), int32 xres,
    yres, zres, channels, float32 bbox (xmin, ymin, zmin, xmax, ymax, zmax), then float32
    data[((z·yres + y)·xres + x)·channels + c], little endian. `data` has shape (z, y, x, c)."""
    zres, yres, xres, ch = data.shape
    head = b"VOL" + bytes([3]) + np.array([1, xres, yres, zres, ch], "<i4").tobytes()
    return head + np.asarray(bbox, "<f4").tobytes() + np.ascontiguousarray(data, "<f4").tobytes()


def grid_coords(nx, ny, nz):
    """Voxel-centre coordinates in the unit cube, each of shape (nz, ny, nx) (indexed
    [z, y, x], the .vol order)."""
    c = [(np.arange(n) + 0.5) / n for n in (nz, ny, nx)]
    z, y, x = np.meshgrid(*c, indexing="ij")
    return x, y, z


def wiggles(rng, x, y, z, terms=6, freq=(3, 9)):
    """A smooth deterministic noise in [-1, 1]: a normalised sum of random plane waves."""
    out = np.zeros_like(x)
    for _ in range(terms):
        k = rng.normal(size=3)
        k *= rng.uniform(*freq) / np.linalg.norm(k)
        out += np.sin(k[0] * x + k[1] * y + k[2] * z + rng.uniform(0, 2 * np.pi))
    return out / np.abs(out).max()


def zero_border(data):
    """Sets the outer voxels to 0 (so that clamped look-ups outside the grid, and a boundary
    shape on the grid's box, see no density)."""
    data[[0, -1], :, :] = data[:, [0, -1], :] = data[:, :, [0, -1]] = 0
    return data


def plume(nx, ny, nz, seed):
    """A smoke-like density in [0, 1] on an nx × ny × nz grid: a rising plume bending in x
    (and less in z) that widens with height and fades at both ends, modulated by smooth
    noise; 0 on the outer voxels."""
    rng = np.random.default_rng(seed)
    x, y, z = grid_coords(nx, ny, nz)
    cx = 0.5 + 0.14 * np.sin(2.4 * y + 0.3)
    cz = 0.5 + 0.10 * np.cos(3.1 * y)
    r = 0.07 + 0.15 * y
    d2 = ((x - cx) ** 2 + (z - cz) ** 2) / r**2
    dens = np.exp(-1.5 * d2) * np.sin(np.pi * y) ** 1.2
    dens *= np.clip(0.5 + 0.7 * wiggles(rng, x, y, z, terms=8, freq=(5, 14)), 0, None)
    dens = zero_border(dens)
    return dens / dens.max()


# the bounding box stored in smoke.vol and blocks.vol, used by `use_grid_bbox`
PLUME_BBOX = (-0.7, 0.05, -0.7, 0.7, 1.45, 0.7)


def smoke_vol():
    """24 × 32 × 20 (x, y, z; not a cube, so that a swapped axis or index order shows) smoke
    plume, 1 channel (`plume`); the file's bbox is PLUME_BBOX."""
    return vol_bytes(plume(24, 32, 20, seed=7)[..., None], PLUME_BBOX)


def blocks_vol():
    """The same plume on a coarse 10 × 14 × 8 grid (for `filter_type` nearest: blocks of
    ~0.14 scene units, several pixels wide), 1 channel; the file's bbox is PLUME_BBOX."""
    return vol_bytes(plume(10, 14, 8, seed=9)[..., None], PLUME_BBOX)


def smoke_rgb_vol():
    """16 × 12 × 14 chromatic extinction, 3 channels in [0, 1]: three soft blobs each with
    one dominant channel, overlapping in the middle, times smooth noise; 0 on the outer
    voxels; bbox the unit cube."""
    rng = np.random.default_rng(8)
    x, y, z = grid_coords(16, 12, 14)
    centres = ((0.36, 0.42, 0.45), (0.64, 0.5, 0.5), (0.48, 0.64, 0.58))
    mix = np.array([[1.0, 0.35, 0.15], [0.2, 1.0, 0.3], [0.25, 0.3, 1.0]])
    blobs = [np.exp(-((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) / 0.035) for c in centres]
    data = sum(b[..., None] * m for b, m in zip(blobs, mix, strict=True))
    data *= np.clip(0.75 + 0.3 * wiggles(rng, x, y, z, terms=4, freq=(4, 8)), 0, None)[..., None]
    return vol_bytes(zero_border(data) / data.max(), (0, 0, 0, 1, 1, 1))


def albedo_vol():
    """8 × 8 × 6 RGB single-scattering albedo in [0.25, 0.95]: warm at the bottom, blue-green
    at the top, red tilting along x; bbox the unit cube."""
    x, y, z = grid_coords(8, 8, 6)
    r = 0.95 - 0.55 * y + 0.15 * (x - 0.5)
    g = 0.45 + 0.4 * np.sin(np.pi * y) * (0.8 + 0.2 * z)
    b = 0.25 + 0.7 * y
    data = np.clip(np.stack([r, g, b], -1), 0.25, 0.95)
    return vol_bytes(data, (0, 0, 0, 1, 1, 1))


def weight_vol():
    """12 × 16 × 10 blendphase weight in [0, 1]: a ramp along x with a wave along y and z
    (0 picks the first phase function, 1 the second); bbox the unit cube."""
    x, y, z = grid_coords(12, 16, 10)
    w = np.clip(1.2 * (x - 0.5) + 0.5 + 0.25 * np.sin(2 * np.pi * y + 4 * z), 0, 1)
    return vol_bytes(w[..., None], (0, 0, 0, 1, 1, 1))


# ------------------------------------------------------------------------------ measured BSDF


def tensor_file_bytes(fields):
    """A Mitsuba tensor file (mi.tensor_io's format, data aligned to 8 bytes) of `fields`:
    (name, numpy array) pairs."""
    import struct

    codes = {np.dtype(np.uint8): 1, np.dtype(np.float32): 10}
    arrays = [(name, np.ascontiguousarray(a)) for name, a in fields]
    header = b"tensor_file\0" + struct.pack("<BBI", 1, 0, len(arrays))
    header_len = len(header) + sum(2 + len(n) + 2 + 1 + 8 + 8 * a.ndim for n, a in arrays)

    def align(x):
        return (x + 7) // 8 * 8

    offset = align(header_len)
    body = b""
    for name, a in arrays:
        label = name.encode("utf8")
        header += struct.pack("<H", len(label)) + label + struct.pack("<HBQ", a.ndim, codes[a.dtype], offset)
        header += struct.pack("<" + "Q" * a.ndim, *a.shape)
        data = a.astype(a.dtype.newbyteorder("<")).tobytes()
        body += data + b"\0" * (align(len(data)) - len(data))
        offset += align(len(data))
    header += b"\0" * (align(len(header)) - len(header))
    return header + body


class ContinuousWarp:
    """One normalised slice of Mitsuba's Marginal2D<.., Continuous=true> (mc/marginal2d.rs),
    enough to map a sample-space node s to the VNDF's u_m as Mitsuba's sample() does (f32
    tables; arithmetic in float64, a sub-ulp difference that only moves where a table value sits)."""

    def __init__(self, data):
        self.h, self.w = data.shape
        d = data.astype(np.float64)
        cond = np.cumsum(0.5 / (self.w - 1) * (d[:, :-1] + d[:, 1:]), axis=1)
        marg = np.cumsum(0.5 / (self.h - 1) * (cond[:-1, -1] + cond[1:, -1]))
        norm = np.float32(1.0 / marg[-1])
        self.cond = cond.astype(np.float32) * norm
        self.marg = marg.astype(np.float32) * norm
        self.data = data.astype(np.float32) * norm

    @staticmethod
    def segment(s, inv_width, v0, v1):
        non_const = abs(v0 - v1) > 1e-4 * (v0 + v1)
        divisor = v0 - v1 if non_const else v0 + v1
        s *= 2.0 * inv_width
        if non_const:
            s = v0 - math.sqrt(max(0.0, v0 * v0 + s * (v1 - v0)))
        return s / divisor if divisor != 0 else s

    def sample(self, sx, sy):
        eps = 5.9604645e-8
        sx, sy = min(max(sx, eps), 1 - eps), min(max(sy, eps), 1 - eps)
        row = int(np.searchsorted(self.marg, sy, side="left"))
        row = min(row, self.h - 2)
        if row > 0:
            sy -= self.marg[row - 1]
        r0, r1 = self.cond[row, -1], self.cond[row + 1, -1]
        sy = self.segment(sy, self.h - 1, r0, r1)
        sx *= (1 - sy) * r0 + sy * r1
        c = (1 - sy) * self.cond[row] + sy * self.cond[row + 1]
        col = min(int(np.searchsorted(c, sx, side="left")), self.w - 2)
        if col > 0:
            sx -= c[col - 1]
        v = self.data
        c0 = (1 - sy) * v[row, col] + sy * v[row + 1, col]
        c1 = (1 - sy) * v[row, col + 1] + sy * v[row + 1, col + 1]
        sx = self.segment(sx, self.w - 1, c0, c1)
        return (col + sx) / (self.w - 1), (row + sy) / (self.h - 1)


def measured_bsdf():
    """A synthetic isotropic RGL-format measured BRDF (RGB version) of an analytic GGX
    conductor: α = 0.3, Schlick Fresnel with F0 = (0.95, 0.64, 0.54) (copper-like), 9
    incident elevations 0..80°, 24×24 tables, `jacobian` = 1, so that
      f·cos θo = rgb(s) · D(h) / (4 σ(wi)),  rgb = F(wi·h) G₁(wo, h),
    with s the VNDF warp's sample-space point of h. Fields as Mitsuba's measured.cpp reads
    them: theta_i, phi_i (one value: isotropic), ndf and sigma (over u = (√(2θ/π),
    (φ+π)/2π)), vndf [φi][θi][φ][θ] (D_wi(h)·dω/du, G₁(wi)(wi·h)D/cos θi · 2π²u sin θ),
    luminance (Y of rgb on the sample space, plus 2 % of its mean so that sampling covers
    the support), rgb [φi][θi][3][.][.], description, jacobian."""
    alpha, f0, n, n_theta_i = 0.3, np.array([0.95, 0.64, 0.54]), 24, 9
    u = np.linspace(0.0, 1.0, n)
    theta = u * u * (np.pi / 2)  # u2theta along x (columns)
    phi = (2 * u - 1) * np.pi  # u2phi along y (rows)
    T, P = np.meshgrid(theta, phi)  # [row = φ][col = θ]
    U = np.meshgrid(u, u)[0]

    def ggx_d(cos_t):
        c2 = cos_t * cos_t
        return alpha**2 / (np.pi * (c2 * (alpha**2 - 1) + 1) ** 2)

    def g1(cos_t):
        c2 = np.clip(cos_t * cos_t, 1e-12, 1)
        return 2.0 / (1.0 + np.sqrt(1.0 + alpha**2 * (1 - c2) / c2))

    ndf = ggx_d(np.cos(T)).astype(np.float32)
    sigma = (0.5 * (np.cos(T) + np.sqrt(np.cos(T) ** 2 + alpha**2 * np.sin(T) ** 2))).astype(np.float32)
    theta_i = np.radians(np.linspace(0.0, 80.0, n_theta_i)).astype(np.float32)
    vndf = np.zeros((1, n_theta_i, n, n), np.float32)
    lum = np.zeros_like(vndf)
    rgb = np.zeros((1, n_theta_i, 3, n, n), np.float32)
    for k, ti in enumerate(theta_i.astype(np.float64)):
        wi = np.array([np.sin(ti), 0.0, np.cos(ti)])
        m = np.stack([np.cos(P) * np.sin(T), np.sin(P) * np.sin(T), np.cos(T)], axis=-1)
        wim = np.maximum(m @ wi, 0.0)
        v = g1(wi[2]) * wim * ggx_d(m[..., 2]) / wi[2] * 2 * np.pi**2 * U * np.sin(T)
        vndf[0, k] = v
        warp = ContinuousWarp(vndf[0, k])
        for r in range(n):
            for c in range(n):
                # s = (x, y) = (u[c], u[r]); Mitsuba samples the VNDF at s after the luminance map
                ux, uy = warp.sample(u[c], u[r])
                tm, pm = ux * ux * np.pi / 2, (2 * uy - 1) * np.pi + 0.0  # φ_i = 0
                h = np.array([np.cos(pm) * np.sin(tm), np.sin(pm) * np.sin(tm), np.cos(tm)])
                c_ih = float(h @ wi)
                wo = 2 * c_ih * h - wi
                if wo[2] <= 0 or c_ih <= 0:
                    continue
                fres = f0 + (1 - f0) * (1 - c_ih) ** 5
                rgb[0, k, :, r, c] = fres * g1(wo[2])
        y = 0.2126 * rgb[0, k, 0] + 0.7152 * rgb[0, k, 1] + 0.0722 * rgb[0, k, 2]
        lum[0, k] = y + 0.02 * y.mean()
    desc = np.frombuffer(b"synthetic GGX copper, alpha 0.3 (montelux scripts/make_references.py)", np.uint8)
    return tensor_file_bytes(
        [
            ("description", desc),
            ("phi_i", np.zeros(1, np.float32)),
            ("theta_i", theta_i),
            ("ndf", ndf),
            ("sigma", sigma),
            ("vndf", vndf),
            ("luminance", lum),
            ("rgb", rgb),
            ("jacobian", np.ones(1, np.uint8)),
        ]
    )


def blob_sdf_vol():
    """24³ signed-distance grid (nodes spanning the unit cube, Mitsuba's sdfgrid convention:
    node i at i/(n − 1); a cube of nodes, as Mitsuba 3.9.1 decodes the voxel index of a
    non-cubic grid with the wrong axis length and misses most of its surface), 1 channel: the union of a sphere (centre (0.4, 0.45,
    0.5), radius 0.25) and a rounded box (centre (0.62, 0.5, 0.55), half-sizes (0.18, 0.3,
    0.16), rounding 0.06), min of the two exact distances; bbox the unit cube."""
    nx, ny, nz = 24, 24, 24
    c = [np.arange(n) / (n - 1) for n in (nz, ny, nx)]
    z, y, x = np.meshgrid(*c, indexing="ij")
    sphere = np.sqrt((x - 0.4) ** 2 + (y - 0.45) ** 2 + (z - 0.5) ** 2) - 0.25
    q = np.stack([np.abs(x - 0.62) - 0.12, np.abs(y - 0.5) - 0.24, np.abs(z - 0.55) - 0.10], -1)
    box = np.linalg.norm(np.maximum(q, 0), axis=-1) + np.minimum(q.max(-1), 0) - 0.06
    return vol_bytes(np.minimum(sphere, box)[..., None], (0, 0, 0, 1, 1, 1))


def ellipsoids_ply():
    """Nine ellipsoids in the 3D-Gaussian PLY layout Mitsuba's `ellipsoids` reads (binary,
    float32): x y z nx ny nz f_dc_0 f_dc_1 f_dc_2 opacity scale_0 scale_1 scale_2 rot_0 rot_1
    rot_2 rot_3 (log-scales; rotation quaternion w, x, y, z, not normalised; opacity before
    the sigmoid). Centres on a 3 × 3 grid in x/z at y = 0, scales 0.05–0.17, random
    rotations, opacities from −2 to 4 (one below the 0.01 cut of adaptive clamping)."""
    rng = np.random.default_rng(19)
    rows = []
    for k in range(9):
        cx, cz = (k % 3 - 1) * 0.55, (k // 3 - 1) * 0.55
        centre = [cx + 0.05 * rng.normal(), 0.05 * rng.normal(), cz + 0.05 * rng.normal()]
        scales = np.log(rng.uniform(0.05, 0.17, 3))
        quat = rng.normal(size=4) * 1.7
        opacity = [-6.0, -2.0, -1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 4.0][k]
        rows.append(centre + [0, 0, 0] + list(rng.uniform(-1, 1, 3)) + [opacity] + list(scales) + list(quat))
    names = [
        "x",
        "y",
        "z",
        "nx",
        "ny",
        "nz",
        "f_dc_0",
        "f_dc_1",
        "f_dc_2",
        "opacity",
        "scale_0",
        "scale_1",
        "scale_2",
        "rot_0",
        "rot_1",
        "rot_2",
        "rot_3",
    ]
    head = f"ply\nformat binary_little_endian 1.0\nelement vertex {len(rows)}\n"
    head += "".join(f"property float {n}\n" for n in names) + "end_header\n"
    return head.encode() + np.asarray(rows, "<f4").tobytes()


def make_assets(force):
    import mitsuba as mi

    os.makedirs(ASSETS, exist_ok=True)
    made = []
    for name, make in (
        ("tiles.png", tiles_png),
        ("holes.png", holes_png),
        ("bumps.png", bumps_png),
        ("sky.exr", sky_exr),
        ("slide.exr", slide_exr),
        ("ico.obj", ico_obj),
        ("hair_curves.txt", hair_curves_txt),
        ("strands.txt", strands_txt),
        ("bspline_strands.txt", bspline_strands_txt),
        ("smoke.vol", smoke_vol),
        ("blocks.vol", blocks_vol),
        ("smoke_rgb.vol", smoke_rgb_vol),
        ("albedo.vol", albedo_vol),
        ("weight.vol", weight_vol),
        ("ggx_copper.bsdf", measured_bsdf),
        ("blob_sdf.vol", blob_sdf_vol),
        ("ellipsoids.ply", ellipsoids_ply),
    ):
        path = os.path.join(ASSETS, name)
        if os.path.exists(path) and not force:
            continue
        arr = make()
        if name.endswith(".obj") or name.endswith(".txt"):
            with open(path, "w") as fh:
                fh.write(arr)
        elif name.endswith(".vol") or name.endswith(".bsdf") or name.endswith(".ply"):
            with open(path, "wb") as fh:
                fh.write(arr)
        elif name.endswith(".png"):
            pf = mi.Bitmap.PixelFormat.RGB if arr.shape[2] == 3 else mi.Bitmap.PixelFormat.Y
            bmp = mi.Bitmap(arr, pf)
            bmp.set_srgb_gamma(True)
            bmp.write(path)
        else:
            mi.Bitmap(arr, mi.Bitmap.PixelFormat.RGB).write(path)
        made.append(name)
    return made


# ------------------------------------------------------------------------------ references


def scene_names():
    return sorted(f[:-4] for f in os.listdir(DIR) if f.endswith(".xml"))


def render_reference(name, spp, pass_spp, variant):
    import drjit as dr
    import mitsuba as mi

    path = os.path.join(DIR, f"{name}.xml")
    scene = mi.load_file(path)
    sensor = scene.sensors()[0]
    film = sensor.film()
    w, h = film.crop_size()
    if isinstance(scene.integrator(), mi.AdjointIntegrator):
        return render_adjoint_reference(name, scene, spp, pass_spp, variant)
    moment = mi.load_dict({"type": "moment", "inner": scene.integrator()})
    passes = math.ceil(spp / pass_spp)
    acc, names = None, None
    t0 = time.time()
    for k in range(passes):
        n = min(pass_spp, spp - k * pass_spp)
        moment.render(scene, sensor, seed=k, spp=n, develop=False)
        bmp = film.bitmap(raw=True)
        if names is None:
            names = [f.name for f in bmp.struct_()]
        a = np.array(bmp, dtype=np.float64).reshape(h, w, len(names))
        acc = a if acc is None else acc + a
        dr.sync_thread()
        report_pass(name, k, passes, t0)
    seconds = time.time() - t0
    ch = {c: i for i, c in enumerate(names)}
    wsum = acc[..., ch["W"]]
    assert (wsum > 0).all(), "pixels without weight"
    rgb = np.stack([acc[..., ch[c]] for c in "RGB"], -1) / wsum[..., None]
    m1 = np.stack([acc[..., ch[f"inner.{c}"]] for c in "XYZ"], -1) / wsum[..., None]
    m2 = np.stack([acc[..., ch[f"m2_inner.{c}"]] for c in "XYZ"], -1) / wsum[..., None]
    var_xyz = m2 - m1 * m1
    # the moment integrator's first moment is the same render in XYZ
    xyz_of_rgb = rgb @ SRGB_TO_XYZ.T
    consistency = float(np.abs(xyz_of_rgb - m1).max() / max(np.abs(m1).max(), 1e-30))
    entry = write_reference(
        name, rgb, var_xyz, (w, h, spp, passes, pass_spp), variant, "scene's own, inside moment", seconds
    )
    entry["rgb_vs_xyz_moment_rel"] = consistency
    return entry


def report_pass(name, k, passes, t0):
    """Progress after pass k (0-based) of `passes` begun at time t0: the first, every 16th, the last."""
    if k == 0 or (k + 1) % 16 == 0 or k + 1 == passes:
        el = time.time() - t0
        print(f"  {name}: pass {k + 1}/{passes}, {el:.0f} s (eta {el / (k + 1) * (passes - k - 1):.0f} s)", flush=True)


def write_reference(name, rgb, var_xyz, counts, variant, integrator, seconds, block_var_xyz=None):
    """Write refs/<name>.exr (the mean, RGB) and refs/<name>_var.exr (the per-sample
    variance, computed in XYZ, stored in RGB), with `block_var_xyz` also
    refs/<name>_blockvar.exr (see the docstring), and return the scene's refs.json entry;
    counts = (width, height, spp, passes, pass_spp)."""
    import mitsuba as mi

    w, h, spp, passes, pass_spp = counts
    images = [(f"{name}.exr", rgb), (f"{name}_var.exr", var_xyz @ XYZ_TO_SRGB.T)]
    if block_var_xyz is not None:
        images.append((f"{name}_blockvar.exr", block_var_xyz @ XYZ_TO_SRGB.T))
    os.makedirs(REFS, exist_ok=True)
    for fname, img in images:
        mi.Bitmap(img.astype(np.float32), mi.Bitmap.PixelFormat.RGB).write(os.path.join(REFS, fname))
    extra = {} if block_var_xyz is None else {"block_var": f"refs/{name}_blockvar.exr"}
    return extra | {
        "name": name,
        "scene": f"{name}.xml",
        "file": f"refs/{name}.exr",
        "var": f"refs/{name}_var.exr",
        "width": int(w),
        "height": int(h),
        "spp": int(spp),
        "passes": passes,
        "pass_spp": pass_spp,
        "mitsuba": mi.__version__,
        "variant": variant,
        "integrator": integrator,
        "seconds": round(seconds, 1),
        "date": datetime.date.today().isoformat(),
        "mean_rgb": [float(v) for v in rgb.reshape(-1, 3).mean(0)],
        "mean_var_y": float(var_xyz[..., 1].mean()),
        "min_var_xyz": float(var_xyz.min()),
    }


def render_adjoint_reference(name, scene, spp, pass_spp, variant):
    """The reference of a `ptracer` scene from independent passes (see the docstring)."""
    import drjit as dr

    sensor = scene.sensors()[0]
    w, h = sensor.film().crop_size()
    integrator = scene.integrator()
    passes = math.ceil(spp / pass_spp)
    spp = passes * pass_spp
    s1 = np.zeros((h, w, 3))
    s2 = np.zeros((h, w, 3))
    bh, bw = h // 8, w // 8
    b1 = np.zeros((bh, bw, 3))
    b2 = np.zeros((bh, bw, 3))
    t0 = time.time()
    for k in range(passes):
        img = integrator.render(scene, sensor, seed=k, spp=pass_spp, develop=True)
        a = np.array(img, dtype=np.float64).reshape(h, w, -1)[..., :3]
        xyz = a @ SRGB_TO_XYZ.T
        s1 += xyz
        s2 += xyz * xyz
        block = xyz[: bh * 8, : bw * 8].reshape(bh, 8, bw, 8, 3).mean(axis=(1, 3))
        b1 += block
        b2 += block * block
        dr.sync_thread()
        report_pass(name, k, passes, t0)
    seconds = time.time() - t0
    m1 = s1 / passes
    var_pass = (s2 - passes * m1 * m1) / (passes - 1)
    var_xyz = pass_spp * var_pass
    bm = b1 / passes
    block_var = 64 * pass_spp * (b2 - passes * bm * bm) / (passes - 1)
    block_var_xyz = var_xyz.copy()
    block_var_xyz[: bh * 8, : bw * 8] = np.repeat(np.repeat(block_var, 8, axis=0), 8, axis=1)
    rgb = m1 @ XYZ_TO_SRGB.T
    integrator = "scene's own (ptracer): independent passes, variance from their spread"
    counts = (w, h, spp, passes, pass_spp)
    return write_reference(name, rgb, var_xyz, counts, variant, integrator, seconds, block_var_xyz)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", help="comma-separated names (default: every scenes/validation/*.xml)")
    ap.add_argument(
        "--spp", type=int, help="samples per pixel (default: 4 × test_samples / pixels, rounded up to --pass-spp)"
    )
    ap.add_argument("--pass-spp", type=int, default=256)
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--assets", action="store_true", help="rewrite the assets (textures, mesh) even if present")
    ap.add_argument("--assets-only", action="store_true", help="write the missing assets and stop")
    args = ap.parse_args()

    import mitsuba as mi

    mi.set_variant(args.variant)
    made = make_assets(args.assets)
    if made:
        print("wrote assets:", ", ".join(made))
    if args.assets_only:
        return

    names = args.scenes.split(",") if args.scenes else scene_names()
    refs_path = os.path.join(REFS, "refs.json")
    entries = {}
    if os.path.exists(refs_path):
        with open(refs_path) as f:
            entries = {e["name"]: e for e in json.load(f)}
    for name in names:
        scene = mi.load_file(os.path.join(DIR, f"{name}.xml"))
        w, h = scene.sensors()[0].film().crop_size()
        test_samples = samples_in_test(name)
        ref_samples = 4 * max(test_samples, DEFAULT_TEST_SAMPLES)
        spp = args.spp or math.ceil(ref_samples / (w * h) / args.pass_spp) * args.pass_spp
        if spp < 4 * (test_samples // (w * h)):
            print(f"  warning: {spp} spp is under 4× the test's {test_samples // (w * h)}", flush=True)
        del scene
        print(f"{name}: {w}×{h}, {spp} spp ({args.variant}; the test renders {test_samples} samples)", flush=True)
        e = render_reference(name, spp, args.pass_spp, args.variant)
        if test_samples != DEFAULT_TEST_SAMPLES:
            e["test_samples"] = test_samples
        print(f"  {name}: {e['seconds']} s, mean RGB {e['mean_rgb']}", flush=True)
        entries[name] = e
        # written after every scene, so that an interrupted run keeps what it finished
        with open(refs_path, "w") as f:
            json.dump([entries[k] for k in sorted(entries)], f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    sys.exit(main())
