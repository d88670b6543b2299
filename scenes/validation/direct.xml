<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "direct": Mitsuba's `direct` integrator (one emitter and one BSDF
  sample, MIS) with a spot light (smooth falloff between beam_width and cutoff_angle) and
  a tilted one-sided rectangle area light, over a diffuse floor and wall, a rotated
  diffuse cube, a smooth plastic sphere (its coating mirrors the area light: found by
  BSDF sampling only) and a rough plastic cylinder.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="direct"/>

    <sensor type="perspective">
        <float name="fov" value="50"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0, 1.2, 3.4" target="0, 0.4, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <emitter type="spot">
        <transform name="to_world">
            <lookat origin="1.2, 2.6, 1.4" target="0.1, 0, -0.1" up="0, 1, 0"/>
        </transform>
        <float name="cutoff_angle" value="28"/>
        <float name="beam_width" value="16"/>
        <rgb name="intensity" value="14, 12, 9"/>
    </emitter>

    <!-- area light: 1.2 x 0.8, upper left, facing the scene's centre -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6, 0.4, 1"/>
            <lookat origin="-1.8, 1.5, 0.8" target="0, 0.3, 0" up="0, 1, 0"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="5, 6, 8"/>
        </emitter>
    </shape>

    <!-- floor y = 0 and back wall z = -1.5 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6, 0.6, 0.58"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 2, 1"/>
            <translate value="0, 2, -1.5"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.45, 0.4"/>
        </bsdf>
    </shape>

    <shape type="cube">
        <transform name="to_world">
            <scale value="0.3"/>
            <rotate y="1" angle="35"/>
            <translate value="-0.65, 0.3, -0.3"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.25, 0.15"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.35" y="0.4" z="0.1"/>
        <float name="radius" value="0.4"/>
        <bsdf type="plastic">
            <rgb name="diffuse_reflectance" value="0.1, 0.3, 0.6"/>
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>
    <shape type="cylinder">
        <point name="p0" x="1.1" y="0" z="-0.6"/>
        <point name="p1" x="1.1" y="0.9" z="-0.6"/>
        <float name="radius" value="0.22"/>
        <bsdf type="roughplastic">
            <rgb name="diffuse_reflectance" value="0.7, 0.65, 0.2"/>
            <float name="alpha" value="0.25"/>
        </bsdf>
    </shape>
</scene>
