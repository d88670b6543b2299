<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "pplastic": Mitsuba 3's polarised plastic as its RGB variants render it
  (unpolarised). A sphere of GGX pplastic whose alpha is a checkerboard texture (0.04 / 0.35;
  pplastic, unlike roughplastic, takes a textured roughness) with a coloured specular factor,
  on a floor of default pplastic (Beckmann, alpha 0.1, polypropylene/air) over a diffuse
  checkerboard, and a small sphere of anisotropic Beckmann pplastic given by eta; sky
  environment map and a rectangular area light; path tracer, max_depth 4.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="32"/>
        <transform name="to_world">
            <lookat origin="0, 1.0, 2.7" target="0, 0.4, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="48"/>
            <integer name="height" value="40"/>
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
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="6, 5.5, 5"/>
        </emitter>
    </shape>

    <shape type="sphere">
        <point name="center" x="-0.1" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="pplastic">
            <string name="distribution" value="ggx"/>
            <rgb name="diffuse_reflectance" value="0.1, 0.3, 0.6"/>
            <rgb name="specular_reflectance" value="1.0, 0.85, 0.6"/>
            <texture name="alpha" type="checkerboard">
                <float name="color0" value="0.04"/>
                <float name="color1" value="0.35"/>
                <transform name="to_uv">
                    <scale x="6" y="3"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="0.62" y="0.22" z="0.35"/>
        <float name="radius" value="0.22"/>
        <bsdf type="pplastic">
            <float name="eta" value="1.8"/>
            <rgb name="diffuse_reflectance" value="0.7, 0.35, 0.1"/>
            <float name="alpha_u" value="0.05"/>
            <float name="alpha_v" value="0.4"/>
            <boolean name="sample_visible" value="false"/>
        </bsdf>
    </shape>

    <!-- floor y = 0 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2, 2, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="pplastic">
            <rgb name="specular_reflectance" value="0.8"/>
            <texture name="diffuse_reflectance" type="checkerboard">
                <rgb name="color0" value="0.7, 0.65, 0.55"/>
                <rgb name="color1" value="0.15, 0.2, 0.3"/>
                <transform name="to_uv">
                    <scale x="5" y="5"/>
                </transform>
            </texture>
        </bsdf>
    </shape>
</scene>
