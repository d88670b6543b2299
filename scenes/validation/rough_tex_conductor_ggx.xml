<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "rough_tex_conductor_ggx": a roughconductor (GGX, copper) with
  anisotropic textured roughness: alpha_u from an sRGB bitmap (assets/tiles.png, read as its
  linear luminance, to_uv scale 2) and alpha_v from a checkerboard of RGB colours (read as
  the channel mean of the colour Mitsuba's eval_1 picks), on a sphere, over a diffuse
  checkerboard floor; sky environment map and a rectangular area light; path tracer,
  max_depth 4.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="30"/>
        <transform name="to_world">
            <lookat origin="0, 1.0, 2.7" target="0, 0.42, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="64"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="assets/sky.exr"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.5"/>
            <rotate x="1" angle="90"/>
            <translate value="-0.8, 2.0, 0.8"/>
        </transform>
        <!-- black, as Mitsuba 3 makes an emitter without a BSDF (montelux did not before
             main's 6584edf: explicit here, so these references test roughness alone) -->
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="6, 5.5, 5"/>
        </emitter>
    </shape>

    <shape type="sphere">
        <point name="center" x="0" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <string name="material" value="Cu"/>
            <string name="distribution" value="ggx"/>
            <texture name="alpha_u" type="bitmap">
                <string name="filename" value="assets/tiles.png"/>
                <transform name="to_uv">
                    <scale x="2" y="2"/>
                </transform>
            </texture>
            <texture name="alpha_v" type="checkerboard">
                <rgb name="color0" value="0.02, 0.05, 0.11"/>
                <rgb name="color1" value="0.5, 0.3, 0.4"/>
                <transform name="to_uv">
                    <scale x="8" y="4"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- floor y = 0: a diffuse checkerboard (the colour reading of the texture) -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2, 2, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <texture name="reflectance" type="checkerboard">
                <rgb name="color0" value="0.7, 0.65, 0.55"/>
                <rgb name="color1" value="0.15, 0.2, 0.3"/>
                <transform name="to_uv">
                    <scale x="5" y="5"/>
                </transform>
            </texture>
        </bsdf>
    </shape>
</scene>
