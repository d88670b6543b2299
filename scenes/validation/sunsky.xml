<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "sunsky": Mitsuba's Hosek–Wilkie `sunsky` emitter, its sun placed by
  date, time and location (Lyon, 21 March 2021, 16:40 local time: elevation ≈ 26°), with
  turbidity 4, a coloured ground albedo, sky_scale 1.5, sun_scale 0.8, a sun_aperture of
  1.2° and a to_world turning its z-up frame to this scene's y-up. A diffuse floor, a GGX
  `roughconductor` (Au) sphere and a diffuse sphere; the sky is seen above the horizon
  (the sun is not in view). Path tracer, max_depth 4.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world">
            <lookat origin="0.3, 1.0, 3.6" target="0, 0.6, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="48"/>
            <integer name="height" value="32"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <emitter type="sunsky">
        <float name="latitude" value="45.76"/>
        <float name="longitude" value="4.84"/>
        <float name="timezone" value="1"/>
        <integer name="year" value="2021"/>
        <integer name="month" value="3"/>
        <integer name="day" value="21"/>
        <float name="hour" value="16"/>
        <float name="minute" value="40"/>
        <float name="turbidity" value="4"/>
        <rgb name="albedo" value="0.2, 0.3, 0.15"/>
        <float name="sky_scale" value="1.5"/>
        <float name="sun_scale" value="0.8"/>
        <float name="sun_aperture" value="1.2"/>
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
            <rotate y="1" angle="-30"/>
        </transform>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4, 4, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.55, 0.5, 0.45"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.45" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <string name="material" value="Au"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.15"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.65" y="0.35" z="0.35"/>
        <float name="radius" value="0.35"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.8, 0.8"/>
        </bsdf>
    </shape>
</scene>
