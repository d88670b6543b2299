<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "rough_tex_conductor_beckmann": a roughconductor (Beckmann, gold)
  whose alpha_u and alpha_v are two different checkerboard textures with a to_uv scale
  (the case of issue 22: anisotropic, textured, per hit), on a sphere and on the floor,
  under the sky environment map (assets/sky.exr) and a rectangular area light; path tracer,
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

    <bsdf type="roughconductor" id="gold">
        <string name="material" value="Au"/>
        <string name="distribution" value="beckmann"/>
        <texture name="alpha_u" type="checkerboard">
            <float name="color0" value="0.05"/>
            <float name="color1" value="0.4"/>
            <transform name="to_uv">
                <scale x="6" y="3"/>
            </transform>
        </texture>
        <texture name="alpha_v" type="checkerboard">
            <float name="color0" value="0.3"/>
            <float name="color1" value="0.08"/>
            <transform name="to_uv">
                <scale x="4" y="4"/>
            </transform>
        </texture>
    </bsdf>

    <!-- floor y = 0 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2, 2, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <ref id="gold"/>
    </shape>

    <shape type="sphere">
        <point name="center" x="0" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <ref id="gold"/>
    </shape>
</scene>
