#!/usr/bin/env python3
"""Mitsuba 3's camera rays for crates/montelux/tests/sensors.rs.

For each sensor of CASES (perspective with every fov_axis, focal_length, principal-point
offsets and a crop; orthographic with a scaled to_world and a crop; thinlens with and
without a crop, and a zero aperture; a batch of three), this loads the sensor's XML in Mitsuba 3
(scalar_rgb) and records `Sensor.sample_ray(time, wavelength, position_sample,
aperture_sample)` for a few position samples (crop-relative, in [0,1]^2) and aperture
samples: origin, direction, maxt. The test loads the same XML in montelux and compares its
rays at the same film position (pixels of the full film: crop offset + sample * crop size).

Output: crates/montelux/tests/data/mitsuba_sensor_rays.txt, lines

    case <name> <crop_offset_x> <crop_offset_y> <crop_width> <crop_height>
    xml <the sensor element, one line>
    ray <sx> <sy> <ax> <ay> <ox> <oy> <oz> <dx> <dy> <dz> <maxt>

Run (the venv of scripts/make_references.py; scalar_rgb needs no LLVM):

    /work/mitsuba-venv/bin/python scripts/mitsuba_sensor_rays.py
"""

import os

import mitsuba as mi

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "montelux", "tests", "data", "mitsuba_sensor_rays.txt")

LOOK = '<transform name="to_world"><lookat origin="1, 2, 3" target="0, 0.5, -1" up="0, 1, 0"/></transform>'
SCALED = (
    '<transform name="to_world"><scale x="2" y="3" z="1.5"/>'
    '<lookat origin="1, 2, 3" target="0, 0.5, -1" up="0, 1, 0"/></transform>'
)


def film(w, h, crop=None):
    c = ""
    if crop:
        names = ("crop_offset_x", "crop_offset_y", "crop_width", "crop_height")
        c = "".join(f'<integer name="{n}" value="{v}"/>' for n, v in zip(names, crop, strict=True))
    return f'<film type="hdrfilm"><integer name="width" value="{w}"/><integer name="height" value="{h}"/>{c}</film>'


def f(name, value):
    return f'<float name="{name}" value="{value}"/>'


def s(name, value):
    return f'<string name="{name}" value="{value}"/>'


CASES = [
    ("persp_x", "perspective", f("fov", 50) + LOOK, (48, 32, None)),
    ("persp_y", "perspective", f("fov", 50) + s("fov_axis", "y") + LOOK, (48, 32, None)),
    ("persp_diagonal", "perspective", f("fov", 50) + s("fov_axis", "diagonal") + LOOK, (48, 32, None)),
    ("persp_smaller_wide", "perspective", f("fov", 50) + s("fov_axis", "smaller") + LOOK, (48, 32, None)),
    ("persp_smaller_tall", "perspective", f("fov", 50) + s("fov_axis", "smaller") + LOOK, (32, 48, None)),
    ("persp_larger_wide", "perspective", f("fov", 50) + s("fov_axis", "larger") + LOOK, (48, 32, None)),
    ("persp_larger_tall", "perspective", f("fov", 50) + s("fov_axis", "larger") + LOOK, (32, 48, None)),
    ("persp_focal_length", "perspective", s("focal_length", "35mm") + LOOK, (48, 32, None)),
    (
        "persp_offset_crop",
        "perspective",
        f("fov", 40)
        + f("principal_point_offset_x", 0.1)
        + f("principal_point_offset_y", -0.05)
        + f("near_clip", 0.5)
        + f("far_clip", 50)
        + LOOK,
        (48, 32, (8, 4, 20, 12)),
    ),
    ("ortho_scaled_crop", "orthographic", f("near_clip", 0.5) + f("far_clip", 20) + SCALED, (48, 32, (5, 6, 30, 20))),
    (
        "thinlens",
        "thinlens",
        f("fov", 45)
        + f("aperture_radius", 0.2)
        + f("focus_distance", 3.5)
        + f("near_clip", 0.2)
        + f("far_clip", 40)
        + LOOK,
        (48, 32, None),
    ),
    (
        "thinlens_crop",
        "thinlens",
        f("fov", 30) + s("fov_axis", "y") + f("aperture_radius", 0.05) + f("focus_distance", 2) + LOOK,
        (40, 30, (10, 3, 16, 20)),
    ),
    (
        "batch",
        "batch",
        '<sensor type="perspective">' + f("fov", 40) + s("fov_axis", "y") + LOOK + "</sensor>"
        '<sensor type="orthographic">' + SCALED + "</sensor>"
        '<sensor type="perspective">'
        + f("fov", 30)
        + f("principal_point_offset_x", 0.1)
        + LOOK
        + film(20, 40)
        + "</sensor>",
        (90, 30, None),
    ),
    ("thinlens_zero_aperture", "thinlens", f("aperture_radius", 0) + LOOK, (48, 32, None)),
    (
        "thinlens_default_focus",
        "thinlens",
        f("aperture_radius", 0.1) + s("focal_length", "28mm") + LOOK,
        (48, 32, None),
    ),
]

POSITIONS = [(0.1, 0.2), (0.5, 0.5), (0.93, 0.61), (0.0, 1.0), (0.77, 0.05)]
APERTURES = [(0.5, 0.5), (0.9, 0.3), (0.15, 0.7), (0.02, 0.98)]


def main():
    mi.set_variant("scalar_rgb")
    lines = [f"# Mitsuba {mi.__version__} scalar_rgb Sensor.sample_ray, made by scripts/mitsuba_sensor_rays.py"]
    for name, plugin, params, (w, h, crop) in CASES:
        xml = f'<sensor type="{plugin}">{params}{film(w, h, crop)}</sensor>'
        sensor = mi.load_string(f'<scene version="3.0.0">{xml}</scene>').sensors()[0]
        cx, cy, cw, ch = crop or (0, 0, w, h)
        lines.append(f"case {name} {cx} {cy} {cw} {ch}")
        lines.append(f"xml {xml}")
        for p in POSITIONS:
            for a in APERTURES:
                ray, weight = sensor.sample_ray(0.0, 0.5, mi.Point2f(*p), mi.Point2f(*a))
                assert abs(weight[0] - 1.0) < 1e-6
                nums = [*p, *a, *ray.o, *ray.d, ray.maxt]
                lines.append("ray " + " ".join(f"{float(v):.9g}" for v in nums))
    with open(OUT, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"wrote {OUT}: {len(CASES)} sensors")


if __name__ == "__main__":
    main()
