<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "depth": the geometry of "env" (ground plane, two spheres) seen by
  Mitsuba's `depth` integrator: the distance from the camera's near plane to the first
  surface, 0 where the ray escapes to the sky (the top rows). Gaussian filter: pixels at
  the spheres' silhouettes mix near and far depths, and the sky/ground horizon mixes
  depths with 0.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="depth"/>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0.3, 1.6, 3.6" target="0, 0.35, 0" up="0, 1, 0"/>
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

    <emitter type="constant">
        <rgb name="radiance" value="0.45, 0.55, 0.75"/>
    </emitter>
    <emitter type="point">
        <point name="position" x="1.5" y="3.0" z="1.5"/>
        <rgb name="intensity" value="6, 5.5, 4.5"/>
    </emitter>

    <!-- ground: y = 0, normal +y, 8 x 8 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4, 4, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.15"/>
            <texture type="checkerboard" name="diffuse_reflectance">
                <rgb name="color0" value="0.7, 0.68, 0.62"/>
                <rgb name="color1" value="0.12, 0.14, 0.2"/>
                <transform name="to_uv">
                    <scale x="8" y="8"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="-0.45" y="0.6" z="0"/>
        <float name="radius" value="0.6"/>
        <bsdf type="conductor">
            <string name="material" value="Cu"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.75" y="0.35" z="0.45"/>
        <float name="radius" value="0.35"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.8, 0.8"/>
        </bsdf>
    </shape>
</scene>
