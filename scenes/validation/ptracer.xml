<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "ptracer": Mitsuba's particle tracer (`ptracer`, max_depth 5) on what it
  is for, a caustic seen directly: a smooth `dielectric` sphere (ior 1.5) focusing a small
  `rectangle` area light overhead onto a diffuse floor, beside a diffuse sphere and a back
  wall, the emitter's back hidden from the camera. The glass itself is black (a particle
  tracer cannot see a specular surface: its connections to the camera evaluate the BSDF,
  zero for a Dirac lobe), as in Mitsuba's reference; the area light is seen directly (its own
  points are connected to the camera). 40×40, gaussian filter.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="ptracer">
        <integer name="max_depth" value="5"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0, 2.2, 3.2" target="0, 0.35, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="40"/>
            <integer name="height" value="40"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <!-- light overhead, facing down -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.25, 0.25, 1"/>
            <rotate x="1" angle="90"/>
            <translate x="0.3" y="2.4" z="-0.2"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="60, 55, 45"/>
        </emitter>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
    </shape>

    <!-- floor -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2.5, 2.5, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.65, 0.6"/>
        </bsdf>
    </shape>

    <!-- back wall -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2.5, 1.5, 1"/>
            <translate y="1.5" z="-1.2"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.3, 0.4, 0.6"/>
        </bsdf>
    </shape>

    <!-- glass sphere: the caustic on the floor -->
    <shape type="sphere">
        <point name="center" x="0.15" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>

    <!-- diffuse sphere -->
    <shape type="sphere">
        <point name="center" x="-0.9" y="0.3" z="0.3"/>
        <float name="radius" value="0.3"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.3, 0.2"/>
        </bsdf>
    </shape>
</scene>
