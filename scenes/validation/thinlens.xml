<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "thinlens": depth of field. A `thinlens` camera (aperture_radius 0.25,
  focus_distance 5.05: the depth of the middle sphere's centre) looks over a checkerboard
  floor at three spheres: a diffuse one near the camera (depth ~2.2, circle of confusion
  ~0.14, about 4 pixels), a GGX gold one in focus, and a diffuse one far behind (depth
  ~10, ~2 pixels). The floor's checks go from blurred through sharp to blurred. Lit by a
  rectangle area light and a dim constant environment; path tracer, max_depth 3.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="3"/>
    </integrator>

    <sensor type="thinlens">
        <float name="fov" value="45"/>
        <float name="aperture_radius" value="0.25"/>
        <float name="focus_distance" value="5.05"/>
        <transform name="to_world">
            <lookat origin="0, 1.2, 5" target="0, 0.5, 0" up="0, 1, 0"/>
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
        <rgb name="radiance" value="0.25, 0.3, 0.4"/>
    </emitter>

    <!-- the light: 2 x 2, at y = 4 above the spheres, facing down -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="90"/>
            <translate value="0.5, 4, 0"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="4, 3.8, 3.4"/>
        </emitter>
    </shape>

    <!-- floor: y = 0, 12 x 24, checks of 0.5 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="6, 12, 1"/>
            <rotate x="1" angle="-90"/>
            <translate value="0, 0, -4"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.75, 0.72, 0.65"/>
                <rgb name="color1" value="0.1, 0.12, 0.18"/>
                <transform name="to_uv">
                    <scale x="12" y="24"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- near, out of focus -->
    <shape type="sphere">
        <point name="center" x="-0.55" y="0.3" z="2.9"/>
        <float name="radius" value="0.3"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.15, 0.1"/>
        </bsdf>
    </shape>
    <!-- in focus -->
    <shape type="sphere">
        <point name="center" x="0.15" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <string name="material" value="Au"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.15"/>
        </bsdf>
    </shape>
    <!-- far, out of focus -->
    <shape type="sphere">
        <point name="center" x="1.3" y="0.8" z="-5"/>
        <float name="radius" value="0.8"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.15, 0.35, 0.7"/>
        </bsdf>
    </shape>
</scene>
