<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "crop": an `hdrfilm` crop window. The perspective camera (fov 40 along
  y, principal point shifted by (0.04, -0.03) of the film) maps the full 96 x 64 film; the
  image is its 40 x 32 window at (30, 14), which holds a sphere's silhouette, checks of the
  floor and part of a textured wall. Gaussian filter: at the window's edge the splats of
  samples outside it are missing, as in Mitsuba (no sample_border). Lit by a rectangle
  area light and a constant environment; path tracer, max_depth 3.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="3"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="y"/>
        <float name="principal_point_offset_x" value="0.04"/>
        <float name="principal_point_offset_y" value="-0.03"/>
        <transform name="to_world">
            <lookat origin="0.4, 1.5, 4" target="0, 0.4, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="96"/>
            <integer name="height" value="64"/>
            <integer name="crop_offset_x" value="30"/>
            <integer name="crop_offset_y" value="14"/>
            <integer name="crop_width" value="40"/>
            <integer name="crop_height" value="32"/>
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
    <!-- back wall: z = -1.5, normal +z -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4, 2, 1"/>
            <translate value="0, 2, -1.5"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.55, 0.3, 0.25"/>
                <rgb name="color1" value="0.3, 0.45, 0.6"/>
                <transform name="to_uv">
                    <scale x="4" y="2"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="0.1" y="0.55" z="0"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.2"/>
            <rgb name="diffuse_reflectance" value="0.2, 0.45, 0.7"/>
        </bsdf>
    </shape>
</scene>
