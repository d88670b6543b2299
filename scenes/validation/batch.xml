<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "batch": Mitsuba 3's `batch` sensor renders its sub-sensors side by side
  into one 96 x 48 film, each into a 48 x 48 half: left a perspective camera (fov 40 along
  y, evaluated by Mitsuba against the sub-sensor's own default 768 x 576 film, then drawn
  on the 48 x 48 half), right an orthographic camera from the side (scaled to_world). A
  checkerboard floor, a diffuse and a rough-plastic sphere, a rectangle light and a
  constant environment; path tracer, max_depth 3.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="3"/>
    </integrator>

    <sensor type="batch">
        <sensor type="perspective">
            <float name="fov" value="40"/>
            <string name="fov_axis" value="y"/>
            <transform name="to_world">
                <lookat origin="0, 1.6, 4" target="0, 0.4, 0" up="0, 1, 0"/>
            </transform>
        </sensor>
        <sensor type="orthographic">
            <transform name="to_world">
                <scale x="1.6" y="1.6"/>
                <lookat origin="4, 0.9, 0.2" target="0, 0.5, 0" up="0, 1, 0"/>
            </transform>
        </sensor>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="96"/>
            <integer name="height" value="48"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="0.3, 0.32, 0.38"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.8, 0.8, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="-1, 3, 1"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="6, 5.6, 5"/>
        </emitter>
    </shape>

    <!-- floor: y = 0, 8 x 8, checks of 0.5 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4, 4, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.7, 0.68, 0.6"/>
                <rgb name="color1" value="0.15, 0.2, 0.12"/>
                <transform name="to_uv">
                    <scale x="8" y="8"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="-0.5" y="0.45" z="0.2"/>
        <float name="radius" value="0.45"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.3, 0.15"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.45" y="0.55" z="-0.3"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.2"/>
            <rgb name="diffuse_reflectance" value="0.2, 0.45, 0.7"/>
        </bsdf>
    </shape>
</scene>
