<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "measured": Mitsuba 3's measured BRDF reading an RGL-format .bsdf file
  (assets/ggx_copper.bsdf: a synthetic isotropic RGB measurement of a GGX copper, alpha 0.3,
  written by scripts/make_references.py, since no RGL file may be fetched), on a sphere and,
  through twosided, a tilted rectangle; diffuse checkerboard floor; sky environment map and a
  rectangular area light; path tracer, max_depth 4.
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

    <bsdf type="measured" id="copper">
        <string name="filename" value="assets/ggx_copper.bsdf"/>
    </bsdf>

    <shape type="sphere">
        <point name="center" x="-0.15" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <ref id="copper"/>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.3, 0.4, 1"/>
            <rotate y="1" angle="-35"/>
            <translate value="0.75, 0.4, 0.1"/>
        </transform>
        <bsdf type="twosided">
            <ref id="copper"/>
        </bsdf>
    </shape>

    <!-- floor y = 0 -->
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
