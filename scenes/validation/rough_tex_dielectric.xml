<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "rough_tex_dielectric": a roughdielectric sphere (glass, int_ior 1.5,
  the default Beckmann distribution) whose isotropic alpha is a checkerboard under a
  rotated, scaled and translated to_uv, over a diffuse checkerboard floor (the same texture
  kind read as a colour); sky environment map and a rectangular area light; path tracer,
  max_depth 8.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="8"/>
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
        <bsdf type="roughdielectric">
            <float name="int_ior" value="1.5"/>
            <texture name="alpha" type="checkerboard">
                <float name="color0" value="0.03"/>
                <float name="color1" value="0.35"/>
                <transform name="to_uv">
                    <translate x="0.1" y="0.05"/>
                    <rotate z="1" angle="30"/>
                    <scale x="6" y="3"/>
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
