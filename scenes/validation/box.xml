<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "box": a closed box (six inward-facing rectangles, the camera inside)
  lit only by a rectangular area light under the ceiling, with a diffuse, a rough GGX
  conductor and a smooth dielectric sphere. Path tracer, max_depth 6: most of the light
  on the walls is indirect, the floor has the glass sphere's caustic, and the glass shows
  the room refracted.  Box: x, y in [-1, 1], z in [-1, 2].
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="res" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="6"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="55"/>
        <transform name="to_world">
            <lookat origin="0, 0, 1.9" target="0, -0.1, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="0.75, 0.73, 0.70"/>
    </bsdf>

    <!-- floor, y = -1, normal +y -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1, 1.5, 1"/>
            <rotate x="1" angle="-90"/>
            <translate value="0, -1, 0.5"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- ceiling, y = 1, normal -y -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1, 1.5, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="0, 1, 0.5"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- back wall, z = -1, normal +z -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="0, 0, -1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- front wall (behind the camera), z = 2, normal -z -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate y="1" angle="180"/>
            <translate value="0, 0, 2"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.55, 0.6"/>
        </bsdf>
    </shape>
    <!-- left wall, x = -1, normal +x -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1.5, 1, 1"/>
            <rotate y="1" angle="90"/>
            <translate value="-1, 0, 0.5"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.63, 0.07, 0.05"/>
        </bsdf>
    </shape>
    <!-- right wall, x = 1, normal -x -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1.5, 1, 1"/>
            <rotate y="1" angle="-90"/>
            <translate value="1, 0, 0.5"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.12, 0.45, 0.10"/>
        </bsdf>
    </shape>

    <!-- the light: 0.8 x 0.8 just under the ceiling, facing down -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.4, 0.4, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="0, 0.99, -0.1"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="9, 8, 6.5"/>
        </emitter>
    </shape>

    <shape type="sphere">
        <point name="center" x="-0.55" y="-0.65" z="-0.35"/>
        <float name="radius" value="0.35"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.2, 0.35, 0.7"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.5" y="-0.62" z="-0.45"/>
        <float name="radius" value="0.38"/>
        <bsdf type="roughconductor">
            <string name="material" value="Au"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.2"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.05" y="-0.72" z="0.45"/>
        <float name="radius" value="0.28"/>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>
</scene>
