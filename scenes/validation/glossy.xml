<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "glossy": rough and layered materials under a disk area light and a
  dim constant sky, path tracer with max_depth -1 (unbounded: Russian roulette from
  rr_depth 5 alone ends the paths). A rough dielectric sphere (GGX); a sphere of rough
  plastic under a bump map (a raw greyscale PNG height field); a smooth-shaded triangle
  mesh (assets/ico.obj, vertex normals) of rough plastic; a floor that blends diffuse
  with an anisotropic Beckmann aluminium (blendbsdf).
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="-1"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0, 1.3, 3.2" target="0, 0.35, 0" up="0, 1, 0"/>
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

    <emitter type="constant">
        <rgb name="radiance" value="0.08, 0.1, 0.14"/>
    </emitter>
    <!-- disk light, radius 0.6, facing down, with no BSDF: Mitsuba 3 gives an emitting shape
         without one a black diffuse (reflectance 0). montelux gave it diffuse 0.5, which made
         the floor +0.5 % brighter than Mitsuba's (block max |z| 6.4): a regression test -->
    <shape type="disk">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate x="1" angle="90"/>
            <translate value="0.2, 2.2, 0.5"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="5, 4.6, 4"/>
        </emitter>
    </shape>

    <!-- floor y = 0 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="blendbsdf">
            <float name="weight" value="0.4"/>
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.35, 0.45, 0.35"/>
            </bsdf>
            <bsdf type="roughconductor">
                <string name="material" value="Al"/>
                <string name="distribution" value="beckmann"/>
                <float name="alpha_u" value="0.05"/>
                <float name="alpha_v" value="0.3"/>
            </bsdf>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="-0.55" y="0.4" z="0"/>
        <float name="radius" value="0.4"/>
        <bsdf type="roughdielectric">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.15"/>
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.55" y="0.35" z="0.35"/>
        <float name="radius" value="0.35"/>
        <bsdf type="bumpmap">
            <texture type="bitmap">
                <string name="filename" value="assets/bumps.png"/>
                <boolean name="raw" value="true"/>
            </texture>
            <float name="scale" value="0.08"/>
            <bsdf type="roughplastic">
                <rgb name="diffuse_reflectance" value="0.6, 0.2, 0.15"/>
                <float name="alpha" value="0.2"/>
            </bsdf>
        </bsdf>
    </shape>
    <shape type="obj">
        <string name="filename" value="assets/ico.obj"/>
        <transform name="to_world">
            <scale value="0.3"/>
            <translate value="0.15, 0.3, -0.65"/>
        </transform>
        <bsdf type="roughplastic">
            <rgb name="diffuse_reflectance" value="0.75, 0.75, 0.7"/>
            <float name="alpha" value="0.3"/>
        </bsdf>
    </shape>
</scene>
