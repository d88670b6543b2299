<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "ptracer_lights": Mitsuba's particle tracer (`ptracer`, max_depth 4) with
  the emitters that are not area lights, each sampling its own rays: the EXR sky
  assets/sky.exr as an `envmap` (scale 0.6; seen directly above the horizon: the particle
  tracer connects sky points to the camera, as Mitsuba's does), a `directional` sun, a
  `spot` with a soft edge and a `projector` casting the slide assets/slide.exr (nearest
  texels, scale 6) onto the floor. A diffuse floor, a smooth glass sphere (its caustics from
  the sun and the spot on the floor; the glass itself is black to a particle tracer) and a
  GGX roughconductor sphere (Au, α 0.5). The
  envmap has no to_world (Mitsuba's envmap sample_ray builds its disk in the map's local
  frame: for a rotated map the disk is not perpendicular to the rays: its ptracer renders a
  diffuse floor under sky.exr rotated 60° about x 1.65× brighter than its path tracer).
  40×40, box filter: each connection splats into one pixel, so the pixels are independent,
  as the block test assumes (a gaussian splat correlates neighbours and widens the block
  z-scores by ~1.5: with it, one of five seeds failed the block test at z 6).
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="ptracer">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world">
            <lookat origin="0, 1.3, 3.4" target="0, 0.45, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="40"/>
            <integer name="height" value="40"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="assets/sky.exr"/>
        <float name="scale" value="0.6"/>
    </emitter>

    <emitter type="directional">
        <vector name="direction" x="-0.5" y="-0.8" z="-0.35"/>
        <rgb name="irradiance" value="1.6, 1.4, 1.1"/>
    </emitter>

    <emitter type="spot">
        <transform name="to_world">
            <lookat origin="-1.4, 2.0, 1.4" target="-0.6, 0, 0.8" up="0, 1, 0"/>
        </transform>
        <rgb name="intensity" value="12, 14, 18"/>
        <float name="cutoff_angle" value="28"/>
        <float name="beam_width" value="18"/>
    </emitter>

    <emitter type="projector">
        <texture type="bitmap" name="irradiance">
            <string name="filename" value="assets/slide.exr"/>
            <string name="filter_type" value="nearest"/>
        </texture>
        <float name="scale" value="6"/>
        <float name="fov" value="20"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="1.6, 2.0, 1.6" target="0.7, 0, 0.5" up="0, 1, 0"/>
        </transform>
    </emitter>

    <!-- floor -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2.5, 2.5, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.65, 0.6"/>
        </bsdf>
    </shape>

    <!-- glass sphere -->
    <shape type="sphere">
        <point name="center" x="-0.35" y="0.45" z="0"/>
        <float name="radius" value="0.45"/>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>

    <!-- rough metal sphere -->
    <shape type="sphere">
        <point name="center" x="0.6" y="0.35" z="0.2"/>
        <float name="radius" value="0.35"/>
        <bsdf type="roughconductor">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.5"/>
            <string name="material" value="Au"/>
        </bsdf>
    </shape>
</scene>
